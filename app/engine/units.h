/*
 * units.h -- unit and sign-convention conversion for channels.
 *
 * Units are words ("g", "m/s^2", "deg", "rad/s", ...); each has a dimension and a
 * factor to SI.  Signs are words from opposing pairs (up/down, starboard/port, fwd/aft,
 * ted/teu = trailing edge down/up, nose-up/nose-down, tension/compression); "none" or
 * "-" means the channel has no direction (e.g. unit white noise).  The full lists are in
 * sarec-plugin(7).  Nothing here allocates.
 */
#ifndef SAREC_UNITS_H
#define SAREC_UNITS_H

/* Factor f with value_in_to = f * value_in_from.  0, or -1 if a unit is unknown or the
 * dimensions differ (message in err). */
int units_factor(const char *from, const char *to, double *f, char *err, size_t errlen);

/* +1 if the sign conventions agree, -1 if they are opposite; return 0, or -1 if unrelated
 * or unknown (message in err). */
int units_sign(const char *from, const char *to, double *s, char *err, size_t errlen);

/* 1 if the unit word is known. */
int units_known(const char *unit);

/* 1 if the sign word is known (one of the pairs, or none / -). */
int units_sign_known(const char *sign);

#endif
