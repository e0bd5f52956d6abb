#pragma once
// The walls' backing lines: a smooth line through the centres of each wall row that only a
// grain squeezing through the row feels (issue 22: at S 20 a grain under a deep transient
// overlap passed between two wall grains and left the cell).
//
// Why a line at the centres: a free grain resting in the widest gap of a row (d_min/2, between
// two grains of the smallest radius r_min = 0.4 d) sits with its centre
// sqrt((2 r_min)² − (r_min + d_min/4)²) = 0.53 d above the row's centre line, more than its radius:
// it does not reach the line. Only a grain whose overlaps with the row's grains are already
// deep (0.2 r or more in the widest gap) touches it, so the line does not change the roughness
// the rows give a flow within the contact law's validity bound; it stops the rest.
#include "engine/system.hpp"

namespace granular::engine {

// For every free grain whose disk crosses a wall's centre line, the normal spring-dashpot
// against the line (reduced mass m_i, the grain's restitution, no friction: the line is
// smooth), pushing it back into the cell; the reaction goes to that wall's force (so the top
// wall's pressure control sees it). Returns how many grains touched a line this step.
int backing_line_forces(System& s);

}  // namespace granular::engine
