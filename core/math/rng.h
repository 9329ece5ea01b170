#pragma once
#include <cstdint>

namespace fenestra {

// PCG32 (O'Neill 2014): small state, good statistics, and independent streams, so each
// (seed, pass, chunk) gets its own sequence and results do not depend on scheduling.
class Rng {
  public:
    Rng(uint64_t seed, uint64_t stream) {
        inc_ = (stream << 1u) | 1u;
        next_u32();
        state_ += seed;
        next_u32();
    }
    uint32_t next_u32() {
        uint64_t old = state_;
        state_ = old * 6364136223846793005ULL + inc_;
        auto xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
        auto rot = static_cast<uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
    }
    // Uniform in [0, 1).
    double uniform() {
        uint64_t hi = next_u32(), lo = next_u32();
        return static_cast<double>(((hi << 21) ^ lo) & ((1ULL << 53) - 1)) * 0x1.0p-53;
    }

  private:
    uint64_t state_ = 0, inc_ = 0;
};

// Mixes several integers into one well-distributed 64-bit seed (splitmix64 finaliser).
inline uint64_t mix_seed(uint64_t a, uint64_t b) {
    uint64_t z = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

}  // namespace fenestra
