// Explicit Runge–Kutta integrators for the bearing equations of motion (header-only templates).
//
// Implemented:
//   Rk4Step                 classical 4th-order Runge–Kutta, one fixed step, any scalar (double or
//                           ceres::Jet). Fixed steps with time in double keep the discrete solution
//                           a smooth function of the parameters, so the calibration differentiates
//                           it.
//   Rk4AmplificationFactor  |R(z)| of RK4 for the linear test equation x' = λx, z = hλ.
//   Rk4MaxStableStep        the largest stable fixed step for a set of eigenvalues.
//   IntegrateDormandPrince  adaptive Dormand–Prince 5(4) (FSAL) with error control, breakpoints and
//                           4th-order dense output at requested times; double states only
//                           (step-size selection is not differentiable).
// The split between a *system* and a *stepper* follows Boost.Odeint; "anything differentiated uses
// fixed steps with time in double" follows Drake. A system is any callable
//   void(double t, const State& x, State* dxdt)
// that writes every component of *dxdt (it arrives sized like x). State is an Eigen column vector,
// fixed or dynamic, whose scalar may be double or ceres::Jet (anything Eigen multiplies by double).
//
// RK4 (stage times t, t + h/2, t + h/2, t + h; k_i = f(t + c_i h, x + h Σ_j a_ij k_j)):
//      0   |
//      1/2 | 1/2
//      1/2 | 0    1/2
//      1   | 0    0    1
//     -----+--------------------
//          | 1/6  1/3  1/3  1/6          x(t + h) ≈ x + h (k1 + 2 k2 + 2 k3 + k4) / 6
// Linear stability: x_{n+1} = R(hλ) x_n with R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, the degree-4
// Taylor polynomial of e^z. |R(iy)|² = 1 − y⁶/72 + y⁸/576, so the imaginary-axis limit is |hω| ≤
// 2√2 and an undamped mode loses the fraction ≈ (hω)⁶/72 of its energy per step; the real-axis
// limit is hλ ≥ −2.7852935634 (the real root of z³ + 4z² + 12z + 24).
//
// Dormand–Prince 5(4), FSAL (stage 7 is evaluated at the new state and reused as the next k1):
//      0    |
//      1/5  | 1/5
//      3/10 | 3/40        9/40
//      4/5  | 44/45       −56/15       32/9
//      8/9  | 19372/6561  −25360/2187  64448/6561  −212/729
//      1    | 9017/3168   −355/33      46732/5247  49/176   −5103/18656
//      1    | 35/384      0            500/1113    125/192  −2187/6784    11/84
//     ------+--------------------------------------------------------------------------------
//      b    | 35/384      0            500/1113    125/192  −2187/6784    11/84     0     (5th)
//      b̂    | 5179/57600  0            7571/16695  393/640  −92097/339200 187/2100  1/40  (4th)
// The solution is propagated with b (local extrapolation); the error estimate is e = h Σ (b_i −
// b̂_i) k_i, accepted when max_i |e_i| / (atol + rtol max(|x_i|, |x_new_i|)) ≤ 1. The next step is
// h · clamp(0.9 err^(−1/5), 0.2, 5), limited to max_step, with no growth directly after a rejection
// or after a step shortened to land on a breakpoint or t1. Dense output for
// θ = (s − t)/h ∈ [0, 1], with Δ = x_new − x:
//   x(t + θh) = x + θ (Δ + (1 − θ) (h k1 − Δ + θ (2Δ − h (k1 + k7) + (1 − θ) h Σ d_i k_i)))
//   d = (−12715105075/11282082432, 0, 87487479700/32700410799, −10690763975/1880347072,
//        701980252875/199316789632, −1453857185/822651844, 69997945/29380423).
// Breakpoints: a step that would cross a breakpoint is shortened to end on it exactly. Its c = 1
// stages are evaluated at the largest double below the breakpoint and the next step re-evaluates k1
// at the smallest double above it (FSAL reuse is dropped there), so a right-hand side that jumps at
// the breakpoint is sampled on one side only within each step, whichever side it assigns the edge
// to.
//
// Sources:
// - [Butcher, 1987] J. C. Butcher. The Numerical Analysis of Ordinary Differential Equations.
//   John Wiley & Sons, 1987. (RK4 tableau.)
// - [Dormand, 1980] J. R. Dormand and P. J. Prince. A family of embedded Runge-Kutta formulae.
//   J. Comput. Appl. Math. 6 (1980) 19–26. (Tableau, b and b̂.)
// - [Hairer, 1993] E. Hairer, S. Noersett, and G. Wanner. Solving ODEs I. 2nd rev. ed. Springer,
//   1993. Sections II.4 (step-size control), II.5 (DOPRI5) and II.6 (dense output; the d_i are
//   Shampine's, as in Hairer's DOPRI5 code).
// - [Hairer, 1996] E. Hairer and G. Wanner. Solving ODEs II. 2nd rev. ed. Springer, 1996.
//   Section IV.2 (stability functions of explicit methods).
//
// Example:
//   auto oscillator = [](double t, const Eigen::Vector2d& x, Eigen::Vector2d* dxdt) {
//     (*dxdt) << x(1), -x(0);
//   };
//   Eigen::Vector2d x(1.0, 0.0);
//   for (int n = 0; n < 1000; ++n) Rk4Step(oscillator, n * 1e-3, 1e-3, &x);  // x ≈ (cos 1, −sin 1)
//
//   DormandPrinceOptions options;  options.max_step = 0.1;  options.rtol = 1e-10;
//   std::vector<double> samples = {0.25, 0.5, 0.75};
//   auto record = [](double t, const Eigen::Vector2d& x) { /* store x at t */ };
//   Eigen::Vector2d y(1.0, 0.0);
//   DormandPrinceSummary s =
//       IntegrateDormandPrince(oscillator, 0.0, 1.0, &y, samples, record, {}, options);
//   // s.success; y ≈ (cos 1, −sin 1); record saw t = 0.25, 0.5, 0.75 from the dense output.
#ifndef BEARINGCAL_MODEL_INTEGRATORS_H_
#define BEARINGCAL_MODEL_INTEGRATORS_H_

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace bearingcal {

// One classical RK4 step of size h from (t, *x), in place. Stage times are exactly t, t + 0.5 * h
// and t + h (callers may cache time-only quantities keyed on these doubles). If k1_out is not null
// it receives k1 = f(t, x) at the start of the step (an acceleration output at t for free); it must
// not alias x.
template <typename State, typename System>
void Rk4Step(System& system, double t, double h, State* x, State* k1_out = nullptr) {
  const double t_mid = t + 0.5 * h;
  const double t_end = t + h;
  const double half_h = 0.5 * h;
  const Eigen::Index n = x->size();
  // Sized, not zeroed: a system writes every component of its *dxdt.
  State k1, k2, k3, k4;
  k1.resize(n);
  k2.resize(n);
  k3.resize(n);
  k4.resize(n);
  system(t, *x, &k1);
  State stage = *x + half_h * k1;
  system(t_mid, stage, &k2);
  stage = *x + half_h * k2;
  system(t_mid, stage, &k3);
  stage = *x + h * k3;
  system(t_end, stage, &k4);
  *x += (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4);
  if (k1_out != nullptr) *k1_out = k1;
}

// |R(z)| with R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 (RK4 applied to x' = λx, z = hλ).
inline double Rk4AmplificationFactor(std::complex<double> z) {
  return std::abs(1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0))));
}

// The largest h with |R(hλ)| ≤ 1 for every λ in `eigenvalues`: along each ray z = s λ/|λ| the
// outermost s with |R| ≤ 1 is bracketed by a scan of s ∈ (0, 7] (|R(z)| > 1 for |z| ≥ 7) and
// refined by bisection; the answer is the minimum of s/|λ|. Zero eigenvalues impose nothing (+inf
// if all are zero); a ray that misses the stability region (a mode growing too fast, Re λ ≫ 0)
// gives 0; a non-finite eigenvalue gives NaN. λ = iω gives 2√2/|ω|; a real λ < 0
// gives 2.7852935634/|λ|.
inline double Rk4MaxStableStep(const std::vector<std::complex<double>>& eigenvalues) {
  constexpr double kScanRadius = 7.0;
  constexpr int kScanPoints = 7000;
  double max_step = std::numeric_limits<double>::infinity();
  for (const std::complex<double>& lambda : eigenvalues) {
    if (!std::isfinite(lambda.real()) || !std::isfinite(lambda.imag())) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    const double magnitude = std::abs(lambda);
    if (magnitude == 0.0) continue;
    const std::complex<double> direction = lambda / magnitude;
    auto stable = [&direction](double s) { return Rk4AmplificationFactor(s * direction) <= 1.0; };
    double radius = 0.0;
    for (int k = kScanPoints - 1; k >= 1; --k) {
      const double s = kScanRadius * k / kScanPoints;
      if (!stable(s)) continue;
      double lo = s;                                    // stable
      double hi = kScanRadius * (k + 1) / kScanPoints;  // unstable
      for (int iteration = 0; iteration < 200 && hi - lo > 1e-16 * hi; ++iteration) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        (stable(mid) ? lo : hi) = mid;
      }
      radius = lo;
      break;
    }
    max_step = std::min(max_step, radius / magnitude);
  }
  return max_step;
}

// Settings of IntegrateDormandPrince. The defaults are the bearing simulator's (time in seconds).
struct DormandPrinceOptions {
  double rtol = 1e-8;          // relative tolerance, ≥ 0
  double atol = 1e-12;         // absolute tolerance, ≥ 0 (rtol + atol > 0)
  double initial_step = 1e-6;  // first trial step, > 0 (clamped to max_step)
  double max_step = 5e-6;      // > 0, may be +inf
  double min_step = 1e-14;     // failure if the error control needs a step below this; ≥ 0
  long max_steps = 100000000;  // accepted + rejected steps before failure, > 0

  // False, with a message naming the field and the accepted range, if a setting is unusable.
  bool IsValid(std::string* error) const {
    std::ostringstream message;
    message.precision(17);
    if (!std::isfinite(rtol) || rtol < 0.0) {
      message << "rtol must be finite and >= 0, got " << rtol;
    } else if (!std::isfinite(atol) || atol < 0.0) {
      message << "atol must be finite and >= 0, got " << atol;
    } else if (rtol == 0.0 && atol == 0.0) {
      message << "rtol and atol must not both be 0";
    } else if (!std::isfinite(initial_step) || !(initial_step > 0.0)) {
      message << "initial_step must be finite and > 0, got " << initial_step;
    } else if (!(max_step > 0.0)) {
      message << "max_step must be > 0 (or +inf), got " << max_step;
    } else if (!std::isfinite(min_step) || min_step < 0.0 || min_step >= max_step) {
      message << "min_step must be finite, >= 0 and < max_step (" << max_step << "), got "
              << min_step;
    } else if (max_steps <= 0) {
      message << "max_steps must be > 0, got " << max_steps;
    } else {
      return true;
    }
    if (error != nullptr) *error = "DormandPrinceOptions: " + message.str();
    return false;
  }
};

struct DormandPrinceSummary {
  long accepted_steps = 0;
  long rejected_steps = 0;
  long function_evaluations = 0;
  bool success = false;
  std::string message;  // empty on success; what went wrong, and at which t, otherwise
};

// Integrates x' = f(t, x) from t0 to t1 ≥ t0 with adaptive Dormand–Prince 5(4); *x holds x(t0) on
// entry and x(t1) on success (on failure: the last accepted state, whose time the message names).
// `output(t, x)` is called once per entry of `output_times` (non-decreasing, within [t0, t1]), in
// order, with the dense-output state; times equal to a step end (t0, a breakpoint, t1) get that
// step's state itself. Steps end exactly on every breakpoint in (t0, t1) (any order; others are
// ignored); see the header comment for the one-sided evaluation at breakpoints. Fails (success =
// false, message set) on invalid options or arguments, a NaN/Inf in any stage or state, a step the
// error control needs below min_step, or more than max_steps steps.
template <typename System, typename Vector, typename Output>
DormandPrinceSummary IntegrateDormandPrince(System& system, double t0, double t1, Vector* x,
                                            const std::vector<double>& output_times, Output& output,
                                            const std::vector<double>& breakpoints,
                                            const DormandPrinceOptions& options) {
  static_assert(std::is_same<typename Vector::Scalar, double>::value,
                "IntegrateDormandPrince integrates double states only; differentiate Rk4Step");
  constexpr double c2 = 1.0 / 5.0, c3 = 3.0 / 10.0, c4 = 4.0 / 5.0, c5 = 8.0 / 9.0;
  constexpr double a21 = 1.0 / 5.0;
  constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
  constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
  constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0,
                   a54 = -212.0 / 729.0;
  constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                   a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
  constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0,
                   b5 = -2187.0 / 6784.0, b6 = 11.0 / 84.0;
  // e_i = b_i − b̂_i.
  constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                   e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
  constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                   d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                   d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
  constexpr double kSafety = 0.9, kMinFactor = 0.2, kMaxFactor = 5.0;
  constexpr double kInf = std::numeric_limits<double>::infinity();

  DormandPrinceSummary summary;
  std::ostringstream message;
  message.precision(17);
  auto fail = [&summary, &message]() {
    summary.success = false;
    summary.message = "IntegrateDormandPrince: " + message.str();
    return summary;
  };
  if (!options.IsValid(&summary.message)) return summary;
  if (x == nullptr) {
    message << "x is null";
    return fail();
  }
  if (!std::isfinite(t0) || !std::isfinite(t1) || t1 < t0) {
    message << "need finite t0 <= t1, got t0 = " << t0 << ", t1 = " << t1;
    return fail();
  }
  if (!x->allFinite()) {
    message << "non-finite initial state at t = " << t0;
    return fail();
  }
  for (size_t i = 0; i < output_times.size(); ++i) {
    const double s = output_times[i];
    if (!(s >= t0 && s <= t1) || (i > 0 && s < output_times[i - 1])) {
      message << "output_times must be non-decreasing and within [t0, t1] = [" << t0 << ", " << t1
              << "]; entry " << i << " is " << s;
      return fail();
    }
  }
  std::vector<double> stops;
  for (double b : breakpoints) {
    if (b > t0 && b < t1) stops.push_back(b);
  }
  std::sort(stops.begin(), stops.end());
  stops.erase(std::unique(stops.begin(), stops.end()), stops.end());

  const Eigen::Index n = x->size();
  Vector k1 = Vector::Zero(n), k2 = Vector::Zero(n), k3 = Vector::Zero(n), k4 = Vector::Zero(n),
         k5 = Vector::Zero(n), k6 = Vector::Zero(n), k7 = Vector::Zero(n);
  Vector stage = Vector::Zero(n), x_new = Vector::Zero(n);
  Vector delta = Vector::Zero(n), r3 = Vector::Zero(n), r4 = Vector::Zero(n), r5 = Vector::Zero(n);
  Vector dense = Vector::Zero(n);
  auto evaluate = [&system, &summary](double t, const Vector& state, Vector* derivative) {
    system(t, state, derivative);
    ++summary.function_evaluations;
    return derivative->allFinite();
  };

  double t = t0;
  size_t next_output = 0;
  while (next_output < output_times.size() && output_times[next_output] == t0) {
    output(t0, static_cast<const Vector&>(*x));
    ++next_output;
  }
  if (t1 == t0) {
    summary.success = true;
    return summary;
  }
  if (!evaluate(t, *x, &k1)) {
    message << "non-finite derivative at t = " << t;
    return fail();
  }
  double h = std::min(options.initial_step, options.max_step);
  bool last_rejected = false;
  size_t next_stop = 0;
  while (t < t1) {
    if (summary.accepted_steps + summary.rejected_steps >= options.max_steps) {
      message << "more than max_steps = " << options.max_steps << " steps; stopped at t = " << t;
      return fail();
    }
    while (next_stop < stops.size() && stops[next_stop] <= t) ++next_stop;
    const bool to_breakpoint = next_stop < stops.size();
    const double target = to_breakpoint ? stops[next_stop] : t1;
    h = std::min(h, options.max_step);
    const double remaining = target - t;
    double step = h;
    bool lands = false;
    if (remaining <= h) {
      step = remaining;
      lands = true;
    } else if (remaining < 2.0 * h) {
      step = 0.5 * remaining;  // two equal steps instead of one long one and a sliver
    }
    const double t_new = lands ? target : t + step;
    if (!(t_new > t)) {
      message << "step size " << step << " underflows time at t = " << t;
      return fail();
    }
    // Stages at c = 1 of a step that ends on a breakpoint see the left side of it.
    const double t_end = (lands && to_breakpoint) ? std::nextafter(target, -kInf) : t_new;

    bool finite = true;
    stage = *x + step * (a21 * k1);
    finite = finite && evaluate(t + c2 * step, stage, &k2);
    stage = *x + step * (a31 * k1 + a32 * k2);
    finite = finite && evaluate(t + c3 * step, stage, &k3);
    stage = *x + step * (a41 * k1 + a42 * k2 + a43 * k3);
    finite = finite && evaluate(t + c4 * step, stage, &k4);
    stage = *x + step * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4);
    finite = finite && evaluate(t + c5 * step, stage, &k5);
    stage = *x + step * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5);
    finite = finite && evaluate(t_end, stage, &k6);
    if (finite) {
      x_new = *x + step * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
      finite = x_new.allFinite() && evaluate(t_end, x_new, &k7);
    }
    if (!finite) {
      message << "non-finite state or derivative in the step from t = " << t << " (h = " << step
              << ")";
      return fail();
    }

    double err = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double e = std::abs(
          step * (e1 * k1(i) + e3 * k3(i) + e4 * k4(i) + e5 * k5(i) + e6 * k6(i) + e7 * k7(i)));
      const double scale =
          options.atol + options.rtol * std::max(std::abs((*x)(i)), std::abs(x_new(i)));
      err = std::max(err, scale > 0.0 ? e / scale : (e > 0.0 ? kInf : 0.0));
    }

    if (!(err <= 1.0)) {
      ++summary.rejected_steps;
      last_rejected = true;
      h = step * std::max(kMinFactor, kSafety * std::pow(err, -0.2));
      if (h < options.min_step) {
        message << "step size " << h << " below min_step = " << options.min_step << " at t = " << t
                << " (error ratio " << err << ")";
        return fail();
      }
      continue;
    }

    ++summary.accepted_steps;
    bool dense_ready = false;
    while (next_output < output_times.size() && output_times[next_output] <= t_new) {
      const double s = output_times[next_output];
      if (s == t_new) {
        output(s, static_cast<const Vector&>(x_new));
      } else {
        if (!dense_ready) {
          delta = x_new - *x;
          r3 = step * k1 - delta;
          r4 = delta - step * k7 - r3;
          r5 = step * (d1 * k1 + d3 * k3 + d4 * k4 + d5 * k5 + d6 * k6 + d7 * k7);
          dense_ready = true;
        }
        const double theta = (s - t) / step;
        const double theta1 = 1.0 - theta;
        dense = *x + theta * (delta + theta1 * (r3 + theta * (r4 + theta1 * r5)));
        output(s, static_cast<const Vector&>(dense));
      }
      ++next_output;
    }
    x->swap(x_new);
    t = t_new;
    if (lands && to_breakpoint) {
      ++next_stop;
      if (!evaluate(std::nextafter(t, kInf), *x, &k1)) {
        message << "non-finite derivative just after the breakpoint t = " << t;
        return fail();
      }
    } else {
      k1.swap(k7);
    }
    // The controller's proposal; after a step shortened to land on a target it may shrink h
    // but not grow it, and directly after a rejection it may not grow at all.
    const double proposal = err == 0.0 ? kInf : kSafety * step * std::pow(err, -0.2);
    h = std::min(proposal, (step < h || last_rejected) ? h : kMaxFactor * h);
    last_rejected = false;
    if (h < options.min_step && t < t1) {
      message << "step size " << h << " below min_step = " << options.min_step << " at t = " << t
              << " (error ratio " << err << ")";
      return fail();
    }
  }
  summary.success = true;
  return summary;
}

}  // namespace bearingcal

#endif  // BEARINGCAL_MODEL_INTEGRATORS_H_
