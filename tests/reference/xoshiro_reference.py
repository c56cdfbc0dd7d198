#!/usr/bin/env python3
"""Prints the first outputs of xoshiro256++ 1.0 from state {1, 2, 3, 4}, and wpg::stream_seed of a
few seeds and streams, for tests/test_random.cpp.

A direct transcription of the reference C code by Blackman and Vigna (prng.di.unimi.it).
"""
M = (1 << 64) - 1


def rotl(x, k):
    return ((x << k) | (x >> (64 - k))) & M


def xoshiro256pp(s):
    while True:
        result = (rotl((s[0] + s[3]) & M, 23) + s[0]) & M
        t = (s[1] << 17) & M
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = rotl(s[3], 45)
        yield result


def stream_seed(seed, stream):
    """SplitMix64's output function of seed + (stream + 1) * 0xd1b54a32d192ed03 (wpg::stream_seed)."""
    z = (seed + (stream + 1) * 0xD1B54A32D192ED03) & M
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M
    return z ^ (z >> 31)


if __name__ == "__main__":
    gen = xoshiro256pp([1, 2, 3, 4])
    print([next(gen) for _ in range(5)])
    print([stream_seed(seed, stream) for seed, stream in [(1, 1), (1, 0), (0, 1), (M, 1)]])
