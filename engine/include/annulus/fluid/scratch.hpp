#pragma once
// A working buffer that a copy of its owner does not copy: the coupled solver copies whole
// MpsSolver states every interface iteration, and per-step scratch (rebuilt before every use)
// would otherwise be copied with them. A copy starts empty; an assignment keeps the target's own
// buffer (and its capacity).
namespace annulus::fluid {

template <class T>
struct Scratch : T {
  Scratch() = default;
  Scratch(const Scratch&) : T() {}
  Scratch& operator=(const Scratch&) { return *this; }
  Scratch(Scratch&&) noexcept = default;
  Scratch& operator=(Scratch&&) noexcept = default;
  ~Scratch() = default;
};

}  // namespace annulus::fluid
