// The reproducible random streams of the studies (vehicle_sampler.cpp, sweep_plan.cpp): draw k of
// seed s has a stream of its own, so it is the same however many are drawn, in whichever order,
// thread or process.
#pragma once

#include <cstdint>
#include <random>

namespace keelson::studies::detail {

// The stream of draw `index`: the seed and the index, as four 32-bit words, through seed_seq
// (both std::seed_seq and std::mt19937_64 are specified exactly by the C++ standard).
inline std::mt19937_64 stream(std::uint64_t seed, std::uint64_t index) {
  std::seed_seq words{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                      static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32)};
  return std::mt19937_64(words);
}

// A uniform on the open interval (0, 1): the top 53 bits, offset by half a step, so that an
// inverse CDF of it is always finite (std::uniform_real_distribution is not specified across
// standard libraries).
inline double open_uniform(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

}  // namespace keelson::studies::detail
