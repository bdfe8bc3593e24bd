// The straightforward form of the dynamics the optimised model and plant must
// reproduce: each leg's mass-matrix and bias terms assembled one leg at a time
// (as the model computed them before its one-pass kernel), and M solved with
// Eigen's LLT. Test-only: tests/model and tests/sim compare against it.
#pragma once

#include "stewart/model/dynamics.hpp"

namespace stewart::reference {

// M, h and the leg geometry at a state, leg by leg.
void mass_matrix_and_bias(const Geometry& g, const MassProps& m, const RigidState& s, Mat6& M, Vec6& h,
                          LegGeometry& legs) noexcept;

// M^-1 (J^T tau - h) with Eigen's LLT.
Vec6 forward_dynamics(const Geometry& g, const MassProps& m, const RigidState& s, const LegVec& tau) noexcept;

}  // namespace stewart::reference
