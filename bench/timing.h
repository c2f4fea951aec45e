// Timing contenders against each other on a shared, noisy machine: in turns, so that a slow
// spell falls on all of them rather than on one (DESIGN 7: performance as ratios measured
// together).
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <vector>

namespace aplod {

// Each of `fns`' milliseconds, round by round: a round calls every one once, in order;
// `rounds` rounds, and more where those took under a quarter of a second together (a 1 ms
// frame's best of 3 is mostly its warm-up: the caches, the worker threads), up to 1000.
template <class... Fns>
std::array<std::vector<double>, sizeof...(Fns)> millisecondsInTurns(int rounds, Fns&&... fns) {
  std::array<std::vector<double>, sizeof...(Fns)> times;
  double total = 0;
  for (int i = 0; i < std::max(1, rounds) || (total < 250 && i < 1000); ++i) {
    size_t k = 0;
    auto time = [&](auto& fn) {
      const auto start = std::chrono::steady_clock::now();
      fn();
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      times[k++].push_back(ms), total += ms;
    };
    (time(fns), ...);
  }
  return times;
}

// The fastest of one contender's runs (millisecondsInTurns gives each at least one).
inline double fastest(const std::vector<double>& times) { return *std::min_element(times.begin(), times.end()); }

// The fastest of each one's runs in turns (millisecondsInTurns).
template <class... Fns>
std::array<double, sizeof...(Fns)> bestMillisecondsInTurns(int rounds, Fns&&... fns) {
  const auto times = millisecondsInTurns(rounds, fns...);
  std::array<double, sizeof...(Fns)> best;
  for (size_t k = 0; k < best.size(); ++k) best[k] = fastest(times[k]);
  return best;
}

// The fastest of one's runs (millisecondsInTurns).
template <class Fn>
double bestMilliseconds(int rounds, Fn&& fn) {
  return bestMillisecondsInTurns(rounds, fn)[0];
}

}  // namespace aplod
