// Generated evacuations: seeded scenarios of any size, for the scaling sweeps and the shipped
// large game (assets/scenarios/evac-64.json).
//
// The UAV starts in the top-left corner and leaves through any periphery cell. The first
// `patrols` casualties are guarded, each by an adversary around it; patrol k's territory and
// movement cycle through every kind the scenario files offer:
//
//   k mod 3   movement            territory (k even: a "ring" object, k odd: a "cells" list)
//   0         clockwise           the 8-cell ring around the casualty | a 3x4 loop around it
//   1         counterclockwise    the same
//   2         random              a band 2 cells wide (k mod 4 = 2), else the ring | the loop
//
//   . . . . . . .      ring (radius 1)    . . . . . .      3x4 loop (10 cells); the casualty C
//   . a a a . . .                         . a a a a .      and the cell beside it are inside
//   . a C a . . .                         . a C . a .
//   . a a a . . .                         . a a a a .
//
// Guarded casualties are drawn at least 6 cells apart (Chebyshev) and 3 from the border, so
// territories neither touch nor hold an exit; the other casualties anywhere off the territories
// and the border. The same shape and seed give the same file everywhere (the project's Rng).
#pragma once

#include <cstdint>
#include <string>

#include "casevac/game/result.h"

namespace casevac {

struct EvacuationShape {
  int size = 64;        ///< the grid is size x size
  int casualties = 24;  ///< rewards, at most kMaxRewards
  int patrols = 8;      ///< guarded casualties (adversaries), at most the casualties
};

/// A generated evacuation as scenario-file JSON (parse_scenario reads it); an error when the
/// shape is out of range or its patrols do not fit the grid.
Result<std::string> generate_evacuation(const EvacuationShape& shape, uint64_t seed);

}  // namespace casevac
