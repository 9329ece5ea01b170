#pragma once
#include <cstdint>

namespace fenestra {

// The splitmix64 finaliser (Steele, Lea and Flood 2014): a bijection that scrambles every bit.
inline uint64_t splitmix64_mix(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

// Mixes two integers into one well-distributed 64-bit seed.
inline uint64_t mix_seed(uint64_t a, uint64_t b) {
    return splitmix64_mix(a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL);
}

// SplitMix64: each number is the finaliser of a counter, so each (seed, pass, chunk) gets its
// own sequence and results do not depend on scheduling. Successive draws do not wait on each
// other's multiplies (as PCG's chained state does), so loops of independent draws overlap.
class Rng {
  public:
    Rng(uint64_t seed, uint64_t stream) : state_(mix_seed(seed, splitmix64_mix(stream))) {}
    // Uniform in [0, 1).
    double uniform() {
        return static_cast<double>(splitmix64_mix(state_ += kGamma) >> 11) * 0x1.0p-53;
    }

  private:
    static constexpr uint64_t kGamma = 0x9E3779B97F4A7C15ULL;
    uint64_t state_;
};

}  // namespace fenestra
