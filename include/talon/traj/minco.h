/// @file
/// MINCO for s = 3 (minimum jerk, quintic pieces) in D = 6 dimensions with M >= 1 pieces.
///
/// Piece i (i = 0..M-1) is \f$ p_i(t) = \sum_{k=0}^{5} c_{i,k} t^k \f$, t in [0, T_i]. Given the
/// head and tail [p, v, a], the M - 1 intermediate waypoints q_i and the durations T_i, the
/// coefficients solve the banded system A(T) c = b(q): at each junction i the rows are, in
/// this order, continuity of jerk and snap, p_i(T_i) = q_i, and continuity of p, v, a (an
/// ordering whose LU needs no pivoting). The result is the unique minimizer of the jerk energy
/// \f$ \int \|p^{(3)}\|^2 dt \f$ through the waypoints.
///
/// Gradient propagation (the adjoint): for a cost K(c, T) with G = dK/dc, solving
/// \f$ A^T \lambda = G \f$ once gives \f$ dK/dq_i = \lambda_{6i+5} \f$ and
/// \f$ dK/dT_i = \partial K/\partial T_i - \lambda^T (\partial A/\partial T_i) c \f$, where each
/// row of \f$ (\partial A/\partial T_i) c \f$ is the next derivative of p_i at T_i.
#pragma once

#include "talon/core/types.h"
#include "talon/traj/banded_lu.h"

namespace talon::traj {

/// Minimum-jerk MINCO in 6 dimensions. The object is a workspace: generate() and
/// propagateGradient() reuse its buffers and do not allocate after reset().
class MincoS3 {
 public:
  static constexpr int kDim = 6;     ///< D, the dimension of the trajectory
  static constexpr int kCoeffs = 6;  ///< coefficients per piece (quintic)

  /// Sets the boundary conditions (columns p, v, a; 6 x 3) and the number of pieces M >= 1.
  void reset(const Mat63& head_pva, const Mat63& tail_pva, int pieces);

  /// Computes the coefficients from waypoints (6 x (M-1)) and durations (M, each > 0) [s].
  /// Throws talon::InputError on a size mismatch or a non-positive or non-finite duration.
  void generate(const Mat6X& waypoints, const VecX& durations);

  /// The coefficients, (6M x 6): row 6i + k holds c_{i,k} (ascending powers of local time).
  const MatX6& coefficients() const { return coeffs_; }
  /// Number of pieces M.
  int pieces() const { return pieces_; }
  /// Piece durations T_1..T_M [s].
  const VecX& durations() const { return durations_; }
  /// Total duration T_sigma [s].
  double totalDuration() const { return durations_.sum(); }
  /// Head boundary condition, columns p, v, a (6 x 3).
  const Mat63& head() const { return head_; }
  /// Tail boundary condition, columns p, v, a (6 x 3).
  const Mat63& tail() const { return tail_; }

  /// The jerk energy \f$ \sum_i \int_0^{T_i} \|p_i^{(3)}\|^2 dt \f$ in closed form.
  double energy() const;
  /// Partial derivatives of energy() w.r.t. the coefficients (6M x 6) and durations (M),
  /// ADDED to @p grad_c and @p grad_T.
  void addEnergyGradient(MatX6* grad_c, VecX* grad_T) const;

  /// Maps dK/dc (6M x 6) and the explicit dK/dT (M) to dK/dwaypoints (6 x (M-1)) and total
  /// dK/ddurations (M) with one banded transposed solve.
  void propagateGradient(const MatX6& grad_c, const VecX& grad_T, Mat6X* grad_waypoints,
                         VecX* grad_durations);

  /// Derivative of order @p order (0..5) of piece @p piece at local time @p t [s].
  Vec6 pieceDerivative(int piece, double t, int order) const;
  /// Derivative of order @p order at global time @p t, clamped to [0, totalDuration()].
  Vec6 derivative(double t, int order) const;
  /// Position [m] at global time @p t [s].
  Vec6 position(double t) const { return derivative(t, 0); }
  /// Velocity [m/s] at global time @p t [s].
  Vec6 velocity(double t) const { return derivative(t, 1); }
  /// Acceleration [m/s^2] at global time @p t [s].
  Vec6 acceleration(double t) const { return derivative(t, 2); }
  /// Jerk [m/s^3] at global time @p t [s].
  Vec6 jerk(double t) const { return derivative(t, 3); }
  /// Snap [m/s^4] at global time @p t [s].
  Vec6 snap(double t) const { return derivative(t, 4); }
  /// The piece containing global time @p t (clamped) and the local time within it.
  int locate(double t, double* local_t) const;

 private:
  Mat63 head_ = Mat63::Zero();
  Mat63 tail_ = Mat63::Zero();
  int pieces_ = 0;
  VecX durations_;
  BandedLu lu_;
  MatX6 coeffs_;
  MatX6 adjoint_;
};

/// Coefficient of c_k in the derivative of order @p order of t^k at time @p t: k!/(k-order)!
/// t^(k-order) (0 when order > k).
double monomialDerivative(int k, int order, double t);

}  // namespace talon::traj
