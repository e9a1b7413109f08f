#pragma once
#include <cstdint>
#include <random>

namespace rocksweep::engine::breakage {

// Uniform double in [0, 1) from the top 53 bits of one mt19937_64 draw. Written out (rather than
// std::uniform_real_distribution) because the standard leaves the algorithm to the library, and
// results must be bit-identical across platforms for the same scene seed.
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace rocksweep::engine::breakage
