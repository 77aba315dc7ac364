"""The spectrum panel (f): Welch PSD of the selected scope's channel over the last 16 s of
the current or last run.  typsec at M 0.5, q 40 with noise on FLAP (set on the `:` line),
TSTEZ: the peak label equals the peak of scipy's Welch PSD (Hann, 2048, 50 %) of the last
16 s of the record (parabolic interpolation, to the two decimals shown) and lies near the
plant's first mode at q 40 (from `sarec rootlocus`); braille in UTF-8, ASCII otherwise;
w/W change the frequency range."""
import csv
import io
import re
import subprocess

import numpy as np
import scipy.signal as ss

import tuitest as tt


def mode_hz():
    out = subprocess.run([tt.SAREC, "rootlocus", tt.PLANT, "--mach", "0.5", "--csv"], check=True,
                         capture_output=True, text=True).stdout
    rows = [r for r in csv.DictReader(io.StringIO(out))
            if abs(float(r["q_psf"]) - 40) <= 1e-12 * 40 and float(r["im"]) > 0]
    return min(float(r["freq_hz"]) for r in rows)


def scipy_peak(x):
    f, p = ss.welch(x, fs=1000, window="hann", nperseg=2048, noverlap=1024, detrend="constant")
    ks = np.nonzero((f >= 0.5) & (f <= 50))[0]
    k = ks[np.argmax(p[ks])]
    a, b, c = np.log(p[k - 1:k + 2])
    off = 0.5 * (a - c) / (a - 2 * b + c)
    return (k + off) * f[1]


tt.pack_laws()
for lang, name in (("C.UTF-8", "u8"), ("C", "asc")):
    t = tt.Tui(tt.run_args("--duration", "20", "--out", f"{name}.h5"), lang=lang, name=name)
    t.wait(r"^SYS2 ")
    t.keys(":")
    t.wait(r"^:$")
    t.type("--excite noise:FLAP:0.5:1-30")
    t.keys("Enter")
    t.wait(r"^Excite noise:FLAP:0\.5:1-30")
    for _ in range(6):  # the selected scope shows TSTEZ
        if re.search(r"^>TSTEZ ", t.screen(), re.M):
            break
        t.keys(">")
        t.wait(r"^>\w+ ")
    t.wait(r"^>TSTEZ ")
    for _ in range(4):
        t.keys("+")
    t.wait(r"pace max")
    t.keys("f")
    t.wait(r"PSD TSTEZ \[g\^2/Hz\]  0-50 Hz  collecting")
    t.keys("r")
    t.wait(r"^Run completed", timeout=30)
    m, s = t.wait(r"PSD TSTEZ \[g\^2/Hz\]  0-50 Hz  16\.0 s Hann 2048 50%  peak ([0-9.]+) Hz")
    print(s)
    lines = s.splitlines()
    assert len(lines) <= 24 and all(len(l) <= 80 for l in lines)
    peak = float(m.group(1))
    with tt.h5_wait(f"{name}.h5") as f:
        x = f["channels/TSTEZ"][:]
    want = scipy_peak(x[-16000:])
    print(f"{lang}: peak {peak} Hz, scipy {want:.3f} Hz, mode {mode_hz():.3f} Hz")
    # the label shows two decimals (a rounding of up to 0.005 Hz, absolute by nature);
    # FFTW vs scipy and the interpolation add ~1e-12 relative: 1e-4 of the peak of margin
    assert abs(peak - want) <= 0.005 + 1e-4 * want, (peak, want)
    assert abs(peak - mode_hz()) < 1.0
    plot = "\n".join(lines[11:-2])
    if lang == "C.UTF-8":
        assert re.search("[\u2801-\u28ff]", plot), "braille trace"
    else:
        assert "*" in plot and not re.search("[^\x00-\x7f]", s), "ASCII trace"
    assert re.search(r"^  Hz +0 .*10 +20 +30 +40 +50$", s, re.M), "frequency axis"
    t.keys("W")
    t.wait(r"0-100 Hz  16\.0 s")
    t.keys("w")
    t.keys("w")
    t.wait(r"0-20 Hz  16\.0 s")
    t.keys("f")
    t.wait(r"^>TSTEZ ")
    t.keys("q")
    t.kill()
print("ok")
