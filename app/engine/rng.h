/*
 * rng.h -- the one seeded random source of a run: xoshiro256** seeded through splitmix64,
 * with Gaussian samples by the polar method.  Deterministic for a seed on every platform.
 */
#ifndef SAREC_RNG_H
#define SAREC_RNG_H

#include <stdint.h>

typedef struct rng {
    uint64_t s[4];
    double spare;
    int has_spare;
} rng;

void rng_seed(rng *r, uint64_t seed);
uint64_t rng_next(rng *r);
/* Uniform in [0, 1). */
double rng_uniform(rng *r);
/* Standard normal. */
double rng_gauss(rng *r);
/* A seed from the clock and the process id, for "--seed clock". */
uint64_t rng_clock_seed(void);

#endif
