#pragma once
#include <cstdint>

namespace fenestra {

// PCG (O'Neill 2014), the 64-bit RXS-M-XS member: small state, good statistics, and
// independent streams, so each (seed, pass, chunk) gets its own sequence and results do not
// depend on scheduling. One 64-bit output per step gives a whole double; the 32-bit member
// took two steps for one, a tenth of a forward ray's cost.
class Rng {
  public:
    Rng(uint64_t seed, uint64_t stream) {
        inc_ = (stream << 1u) | 1u;
        next_u64();
        state_ += seed;
        next_u64();
    }
    uint64_t next_u64() {
        const uint64_t old = state_;
        state_ = old * 6364136223846793005ULL + inc_;
        const uint64_t word = ((old >> ((old >> 59u) + 5u)) ^ old) * 12605985483714917081ULL;
        return (word >> 43u) ^ word;
    }
    // Uniform in [0, 1): the top 53 bits.
    double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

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
