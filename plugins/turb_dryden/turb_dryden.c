/*
 * turb_dryden.c -- the "dryden" turbulence model: vertical gust velocity wg (ft/s, up)
 * and its derivative wgdot (ft/s^2) from unit-variance white noise, by the second-order
 * Dryden shaping filter, Tustin-discretized at the run rate.
 *
 * Spectrum (MIL-F-8785C vertical Dryden form; one-sided in w, rad/s; x = L w / U):
 *     Phi(w) = sigma^2 (L / (pi U)) (1 + 3 x^2) / (1 + x^2)^2,   integral_0^inf = sigma^2
 * Shaping filter (|H(jw)|^2 = pi Phi(w) for unit-intensity white noise; T = L/U):
 *     H(s) = sigma sqrt(T) (1 + sqrt(3) T s) / (1 + T s)^2
 * Tunnel (U = M a, sigma = I U, L), options (asound, intensity, length), the noise
 * scaling u = n / sqrt(h), the Tustin stepping and the wgdot convention are described in
 * turb_common.h.
 *
 * The discrete sequence follows Phi at the Tustin-warped frequency (2/h) tan(w h/2): at
 * 1/10 of the rate the frequency is 3 % high and Phi about 0.3 dB low.  Its variance is
 * the part of sigma^2 that the warp keeps below the Nyquist frequency (about 0.97 sigma^2
 * at 1 kHz, M 0.5, L 4 ft): the rms of wg is slightly under sigma.
 */
#include "turb_common.h"

/* N/D in p = T s:  (sqrt(3) p + 1) / (p^2 + 2 p + 1). */
static const tb_shape DRYDEN = {
    .n = 2,
    .da = {1.0, 2.0},
    .nb = {1.0, 1.7320508075688772},
};

#define TB_MODEL_NAME "dryden"
#define TB_MODEL_DESC "Dryden vertical turbulence, 2nd-order shaping filter, Tustin-discretized"
#define TB_MODEL_SHAPE DRYDEN
#include "turb_rational.h"
