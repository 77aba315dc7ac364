/*
 * turb_vonkarman.c -- the "vonkarman" turbulence model: vertical gust velocity wg (ft/s,
 * up) and its derivative wgdot (ft/s^2) from unit-variance white noise, by a third-order
 * rational approximation of the von Karman shaping filter, Tustin-discretized at the run
 * rate.
 *
 * Spectrum (MIL-F-8785C vertical von Karman form; one-sided in w, rad/s; x = L w / U):
 *     Phi(w) = sigma^2 (L / (pi U)) (1 + (8/3)(1.339 x)^2) / (1 + (1.339 x)^2)^(11/6)
 * Its square root is not rational (the high-frequency slope is -5/3).  The filter is the
 * third-order approximation of MIL-HDBK-1797 (19 Dec 1997), the one MathWorks' Aerospace
 * Blockset uses for its continuous von Karman model; 1797 writes it with its own length
 * scale, half of 8785C's (2 L_1797 = L), which is the L here.  With T = L/U:
 *     H(s) = sigma sqrt(T) (1 + 2.7478 T s + 0.3398 (T s)^2)
 *                        / (1 + 2.9958 T s + 1.9754 (T s)^2 + 0.1539 (T s)^3)
 * (|H(jw)|^2 = pi Phi(w) for unit-intensity white noise, see turb_common.h).
 * Against the exact Phi: within 0.2 dB for x <= 10, 0.5 dB at x = 30, 2 dB at x = 100
 * (the approximation falls as w^-2, not w^-5/3); it holds 96 % of the variance.
 *
 * Tunnel (U = M a, sigma = I U, L), options (asound, intensity, length), the noise
 * scaling u = n / sqrt(h), the Tustin stepping and the wgdot convention: turb_common.h.
 */
#include "turb_common.h"

/* MIL-HDBK-1797's N(p) = 1 + 2.7478 p + 0.3398 p^2 and D(p) = 1 + 2.9958 p + 1.9754 p^2
 * + 0.1539 p^3, p = T s, both divided by 0.1539 so that D is monic (lowest power first). */
static const tb_shape VONKARMAN = {
    .n = 3,
    .da = {1.0 / 0.1539, 2.9958 / 0.1539, 1.9754 / 0.1539},
    .nb = {1.0 / 0.1539, 2.7478 / 0.1539, 0.3398 / 0.1539},
};

#define TB_MODEL_NAME "vonkarman"
#define TB_MODEL_DESC "von Karman vertical turbulence, MIL-HDBK-1797 3rd-order filter, Tustin"
#define TB_MODEL_SHAPE VONKARMAN
#include "turb_rational.h"
