/// @file
/// @brief Monte-Carlo estimate of the SNR of the WP update (paper eq. (5)) for any Sampler and
/// any cost, with a batch-means confidence interval, reproducible and multi-threaded.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <exception>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>

#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/core/types.hpp>
#include <wpg/sampling/antithetic.hpp>
#include <wpg/sampling/gaussian_sampler.hpp>
#include <wpg/sampling/sampler.hpp>
#include <wpg/sampling/shell_sampler.hpp>
#include <wpg/snr/analytic.hpp>
#include <wpg/snr/avx512.hpp>

namespace wpg::snr {

/// Which implementation of monte_carlo_sweep() draws and sums the samples.
enum class Kernel {
  /// `avx512` where it applies (snr::avx512_applies()), else `portable`.
  automatic,
  /// Scalar draws through the sampler's own draw(): the same bits on every x86-64 CPU (and, as
  /// far as the compiler and the C library allow, on every platform). Any sampler.
  portable,
  /// Float32 Box-Muller normals from eight xoshiro256++ lanes and every per-sample sum vectorised
  /// across samples, with AVX-512F, for ShellSampler and GaussianSampler (docs/snr.md,
  /// "Kernels"). Other draws than `portable`'s, hence other results within the interval.
  /// Needs GCC on x86-64 and a CPU with AVX-512F; InvalidArgument otherwise.
  avx512,
};

/// "automatic", "portable" or "avx512".
inline const char* kernel_name(Kernel k) {
  switch (k) {
    case Kernel::automatic:
      return "automatic";
    case Kernel::portable:
      return "portable";
    case Kernel::avx512:
      return "avx512";
  }
  return "?";
}

/// The Kernel called `name` (kernel_name()'s inverse), or none.
inline std::optional<Kernel> kernel_named(std::string_view name) {
  for (const Kernel k : {Kernel::automatic, Kernel::portable, Kernel::avx512}) {
    if (name == kernel_name(k))
      return k;
  }
  return std::nullopt;
}

/// Whether Kernel::avx512 can run for sampler S here: S is a ShellSampler or a GaussianSampler,
/// the build has the kernel (GCC on x86-64) and the CPU has AVX-512F.
template <Sampler S>
bool avx512_applies() {
  return detail::kAvx512Sampler<S> && detail::avx512_available();
}

/// Parameters of monte_carlo(). Every field has a default; `validate()` names the bad one.
template <int N = Dynamic>
struct MonteCarloParams {
  /// Number of updates dw = -(J(w0 + z) + v - b) z drawn in total.
  std::uint64_t samples = 100000;
  /// Seed of the wpg::Rng; batch k draws from the stream of Rng(seed) jumped k times.
  std::uint64_t seed = 1;
  /// Batches of the batch-means interval, and the unit of work handed to threads. The result
  /// depends on (seed, samples, batches), never on `threads`.
  Index batches = 64;
  /// Worker threads (std::jthread); 1 runs on the caller's thread.
  unsigned threads = 1;
  /// sigma_v, the standard deviation of the additive Gaussian noise v added to every J(w0 + z).
  double noise_std = 0.0;
  /// The baseline b. Default: J(w0) itself (no baseline error), evaluated once without noise.
  std::optional<double> baseline = std::nullopt;
  /// The true gradient of J at w0, which defines the parallel direction of eq. (6). Default:
  /// central differences of the (noise-free) cost with step `fd_step * max(1, |w0_i|)`.
  std::optional<Vector<N>> gradient = std::nullopt;
  /// Relative step of the finite-difference gradient.
  double fd_step = 1e-5;
  /// Half-width of the reported intervals in standard errors: 1.96 is about 95 %.
  double interval_z = 1.96;
  /// Integrates the synthetic noise v exactly instead of drawing it: E_v[(c + v)^2] = c^2 +
  /// sigma_v^2 and E_v[c + v] = c (docs/snr.md, "Variance reduction"). Unbiased, one normal fewer
  /// per sample, and never more variance.
  bool exact_noise = false;
  /// Control variates from the sampler's known moments: the powers of z_par up to degree 4 for
  /// the shell, the monomials in z_par and |z|^2 up to degree 6 in z (15) for the Gaussian,
  /// fitted by least squares per estimate (docs/snr.md). Needs an isotropic
  /// sampler whose moments wpg knows: GaussianSampler, ShellSampler, Antithetic of either.
  bool control_variates = false;
  /// Samples drawn at a time before their points are scored (at most a batch's; the avx512
  /// kernel rounds it up to a multiple of 16): a BlockCost gets up to that many times the number
  /// of scales points per call. The result does not depend on it.
  Index block = 256;
  /// The implementation (Kernel). The result depends on it, and on nothing else that is not a
  /// field here: each kernel is bit-identical for any `threads` and `block` on one build and CPU.
  Kernel kernel = Kernel::automatic;

  /// Throws InvalidArgument naming the first bad field. `dim` is the sampler's dimension.
  void validate(Index dim) const {
    constexpr const char* kWho = "snr::MonteCarloParams";
    if (batches < 2)
      detail::fail(kWho, "batches", ">= 2 (the interval needs at least two batch means)", batches);
    if (samples < 2 * static_cast<std::uint64_t>(batches))
      detail::fail(kWho, "samples", ">= 2 * batches = " + std::to_string(2 * batches), samples);
    if (threads < 1)
      detail::fail(kWho, "threads", ">= 1", threads);
    if (block < 1)
      detail::fail(kWho, "block", ">= 1", block);
    detail::require_non_negative(kWho, "noise_std", noise_std);
    if (baseline)
      detail::require_finite(kWho, "baseline", *baseline);
    if (gradient) {
      if (gradient->size() != dim)
        detail::fail(kWho, "gradient size", "the dimension " + std::to_string(dim),
                     gradient->size());
      detail::require_all_finite(kWho, "gradient", *gradient);
    }
    detail::require_positive(kWho, "fd_step", fd_step);
    detail::require_positive(kWho, "interval_z", interval_z);
  }
};

/// A block of points, one per column. Column-major, so its memory is that of a C-order (M, N)
/// array (numpy's default layout), one point per row.
template <int N>
using PointBlock = Eigen::Matrix<double, N, Eigen::Dynamic>;

/// A cost of one point: `c(w)` returns something convertible to double for a
/// `const Vector<N>&`, and `C` is copyable (every batch calls its own copy).
template <class C, int N>
concept PointCost = std::copy_constructible<C> && requires(C& c, const Vector<N>& w) {
  { c(w) } -> std::convertible_to<double>;
};

/// A cost of a block of points: `c(points, values)` writes J of every column of `points` (an
/// `Eigen::Ref<const PointBlock<N>>`, M columns) into `values` (an `Eigen::Ref<Eigen::VectorXd>`
/// of size M), and `C` is copyable. monte_carlo() hands it MonteCarloParams::block samples'
/// points at a time, so a cost with a high fixed cost per call (a Python function) pays it once
/// per block. A type that is both a PointCost and a BlockCost is called per block.
template <class C, int N>
concept BlockCost = std::copy_constructible<C> &&
    requires(C& c, const Eigen::Ref<const PointBlock<N>>& points,
             Eigen::Ref<Eigen::VectorXd> values) {
  c(points, values);
};

/// What monte_carlo() needs of a cost: either form. The result is the same for both forms of
/// the same function, to the bit.
template <class C, int N>
concept CostFunction = PointCost<C, N> || BlockCost<C, N>;

/// A Monte-Carlo estimate with its standard error and the interval value +- z * standard_error.
struct Estimate {
  double value = 0.0;
  double standard_error = 0.0;
  double low = 0.0;
  double high = 0.0;
};

/// E|z|^2 and the normalised radial moments kappa = E|z|^4 / (E|z|^2)^2 and
/// kappa3 = E|z|^6 / (E|z|^2)^3 of an isotropic sampler, the moments the control variates of
/// monte_carlo() need. kappa = kappa3 = 1 means |z| is constant (the shell).
struct IsotropicMoments {
  double mean_sq_norm = 1.0;
  double kappa = 1.0;
  double kappa3 = 1.0;
};

/// z ~ N(0, sigma^2 I): E|z|^2 = N sigma^2, |z|^2 / sigma^2 ~ chi^2_N, so kappa = (N + 2) / N
/// and kappa3 = (N + 2)(N + 4) / N^2.
template <int N>
IsotropicMoments isotropic_moments(const GaussianSampler<N>& s) {
  const auto n = static_cast<double>(s.dim());
  return {.mean_sq_norm = n * s.sigma() * s.sigma(),
          .kappa = (n + 2.0) / n,
          .kappa3 = (n + 2.0) * (n + 4.0) / (n * n)};
}

/// z = r u: E|z|^2 = r^2, kappa = kappa3 = 1.
template <int N>
IsotropicMoments isotropic_moments(const ShellSampler<N>& s) {
  return {.mean_sq_norm = s.radius() * s.radius(), .kappa = 1.0, .kappa3 = 1.0};
}

/// Mirroring keeps the marginal law of every draw.
template <Sampler S>
IsotropicMoments isotropic_moments(const Antithetic<S>& s) {
  return isotropic_moments(s.inner());
}

/// What monte_carlo() measured.
struct MonteCarloResult {
  /// The SNR of paper eq. (5).
  Estimate snr;
  /// The alternative |E dw|^2 / E|dw - E dw|^2 (see snr_about_mean()); not eq. (5).
  Estimate snr_about_mean;
  /// Sample means of the update power per eta^2 (eta cancels in both SNRs).
  UpdatePower power;
  /// Number of samples drawn.
  std::uint64_t samples = 0;
  /// The kernel that drew them: `portable` or `avx512`, never `automatic`.
  Kernel kernel = Kernel::portable;
};

/// What monte_carlo_sweep() measured: one MonteCarloResult per (scale, noise level), all from
/// the same draws (common random numbers).
struct SweepResult {
  std::vector<double> scales;
  std::vector<double> noise_stds;
  /// cells[k * noise_stds.size() + j] is scale k, noise level j.
  std::vector<MonteCarloResult> cells;

  /// The result at scale index `k` and noise index `j`.
  const MonteCarloResult& at(std::size_t k, std::size_t j) const {
    return cells.at(k * noise_stds.size() + j);
  }
};

}  // namespace wpg::snr

namespace wpg::detail {

/// At most 15 control variates (docs/snr.md): fixed-capacity Eigen types in the pooled sums.
inline constexpr int kMaxControls = 15;
using ControlVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxControls, 1>;
using ControlMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxControls, kMaxControls>;

/// The number of control variates of sampler S, known at compile time so the per-sample
/// accumulation uses fixed-size Eigen blocks: 4 when |z| is constant (the shell), else 15.
template <class S>
inline constexpr int control_count = 15;
template <int N>
inline constexpr int control_count<ShellSampler<N>> = 4;
template <class S>
inline constexpr int control_count<Antithetic<S>> = control_count<S>;

/// The K centred control variates of one draw z, written into `h`, with a = z_par / sqrt(E
/// z_par^2) and R = |z|^2 / E|z|^2. K = 4 for a constant |z| (the shell): a, a^3, a^2 - 1,
/// a^4 - E a^4, every power of a up to 4. K = 15 when |z| varies: every a^i R^j with
/// i + 2 j <= 6 (degree 6 in z), each minus its mean. For an isotropic z = rho u the means
/// follow from E u_par^(2l) = (2l - 1)!! / (N (N + 2) ... (N + 2l - 2)) and the normalised
/// radial moments M_k = E rho^(2k) / (E rho^2)^k (M_1 = 1, M_2 = kappa, M_3 = kappa3):
/// E a^(2l) R^j = M_(l+j) N^l E u_par^(2l), and 0 for an odd power of a (docs/snr.md).
template <int K>
struct Controls {
  static_assert(K == 4 || K == 15);
  double along_scale = 1.0;   // 1 / sqrt(E z_par^2)
  double radial_scale = 1.0;  // 1 / E|z|^2
  double kappa = 1.0;
  double kappa3 = 1.0;
  double a4_mean = 3.0;    // E a^4
  double a6_mean = 15.0;   // E a^6
  double a4_r_mean = 3.0;  // E a^4 R

  Controls(const snr::IsotropicMoments& m, Index dim)
      : along_scale(std::sqrt(static_cast<double>(dim) / m.mean_sq_norm)),
        radial_scale(1.0 / m.mean_sq_norm),
        kappa(m.kappa),
        kappa3(m.kappa3),
        a4_mean(3.0 * static_cast<double>(dim) * m.kappa / (static_cast<double>(dim) + 2.0)),
        a6_mean(15.0 * static_cast<double>(dim) * static_cast<double>(dim) * m.kappa3 /
                ((static_cast<double>(dim) + 2.0) * (static_cast<double>(dim) + 4.0))),
        a4_r_mean(3.0 * static_cast<double>(dim) * m.kappa3 / (static_cast<double>(dim) + 2.0)) {}

  template <class Column>
  void operator()(double along, double sq_norm, Column&& h) const {
    const double a = along * along_scale;
    const double a2 = a * a;
    const double a3 = a2 * a;
    const double a4 = a2 * a2;
    h(0) = a;
    h(1) = a3;
    h(2) = a2 - 1.0;
    h(3) = a4 - a4_mean;
    if constexpr (K == 15) {
      const double r = sq_norm * radial_scale;
      const double r2 = r * r;
      h(4) = a * r;
      h(5) = r - 1.0;
      h(6) = r2 - kappa;
      h(7) = a2 * r - kappa;
      h(8) = a4 * a;
      h(9) = a4 * a2 - a6_mean;
      h(10) = a3 * r;
      h(11) = a4 * r - a4_r_mean;
      h(12) = a * r2;
      h(13) = a2 * r2 - kappa3;
      h(14) = r2 * r - kappa3;
    }
  }
};

/// Sums over one batch (or over a set of batches) of monte_carlo_sweep(). For every scale k the
/// scalar targets t (column k of `targets`; c = J(w0 + z) - b, a = z_par, p = |z|^2 - a^2) are
/// c^2 a^2, a^2, c^2 p, p with exact noise, and c^2 a^2, c v a^2, v^2 a^2, c^2 p, c v p, v^2 p
/// with drawn noise v; the vector targets (columns of `update`) are c z, and v z when drawn. The
/// controls h are shared by every scale (they depend on the unscaled draw only).
struct SweepSums {
  double count = 0.0;
  Eigen::MatrixXd targets;         // T x scales
  Eigen::MatrixXd update;          // dim x (V * scales)
  ControlVector controls;          // sum h
  ControlMatrix control_products;  // sum h h^T
  Eigen::MatrixXd cross;           // sum h t^T: controls x (T * scales)

  SweepSums(Index targets_per_scale, Index vectors_per_scale, Index dim, Index scales,
            Index control_count)
      : targets(Eigen::MatrixXd::Zero(targets_per_scale, scales)),
        update(Eigen::MatrixXd::Zero(dim, vectors_per_scale * scales)),
        controls(ControlVector::Zero(control_count)),
        control_products(ControlMatrix::Zero(control_count, control_count)),
        cross(Eigen::MatrixXd::Zero(control_count, targets_per_scale * scales)) {}

  SweepSums& operator+=(const SweepSums& o) {
    count += o.count;
    targets += o.targets;
    update += o.update;
    controls += o.controls;
    control_products += o.control_products;
    cross += o.cross;
    return *this;
  }
  SweepSums operator-(const SweepSums& o) const {
    SweepSums d = *this;
    d.count -= o.count;
    d.targets -= o.targets;
    d.update -= o.update;
    d.controls -= o.controls;
    d.control_products -= o.control_products;
    d.cross -= o.cross;
    return d;
  }
};

/// The update powers of every (scale, noise) cell from pooled sums: the target means, corrected
/// by the least-squares control-variate fit when there are controls (refitted on whatever sums it
/// is given, so the jackknife sees the fit's own variability), combined per noise level. A
/// template (Sums is SweepSums) only so that a translation unit that never runs a sweep does not
/// compile Eigen's LDLT: that took 1.1 s of every compile that includes <wpg/wpg.hpp>.
template <class Sums>
std::vector<snr::UpdatePower> sweep_powers(const Sums& s, std::span<const double> noise_stds,
                                           bool exact_noise) {
  const Index per_scale = s.targets.rows();
  const Index scales = s.targets.cols();
  const Index vectors = exact_noise ? 1 : 2;
  Eigen::MatrixXd mean = s.targets / s.count;
  if (s.controls.size() > 0) {
    const ControlVector h = s.controls / s.count;
    const ControlMatrix cov = s.control_products / s.count - h * h.transpose();
    const Eigen::Map<const Eigen::VectorXd> flat(mean.data(), mean.size());
    const Eigen::MatrixXd cross = s.cross / s.count - h * flat.transpose();
    const Eigen::MatrixXd beta = cov.ldlt().solve(cross);  // controls x (T * scales)
    const Eigen::VectorXd corrected = flat - beta.transpose() * h;
    mean = Eigen::Map<const Eigen::MatrixXd>(corrected.data(), per_scale, scales);
  }
  std::vector<snr::UpdatePower> out;
  out.reserve(static_cast<std::size_t>(scales) * noise_stds.size());
  for (Index k = 0; k < scales; ++k) {
    const auto t = mean.col(k);
    for (const double sd : noise_stds) {
      const double var = sd * sd;
      const bool exact = exact_noise;
      const double parallel = exact ? t(0) + var * t(1) : t(0) + 2.0 * sd * t(1) + var * t(2);
      const double perpendicular = exact ? t(2) + var * t(3) : t(3) + 2.0 * sd * t(4) + var * t(5);
      Eigen::VectorXd m = s.update.col(k * vectors);
      if (!exact)
        m += sd * s.update.col(k * vectors + 1);
      out.push_back({.parallel = parallel,
                     .perpendicular = perpendicular,
                     .mean_norm_sq = m.squaredNorm() / (s.count * s.count)});
    }
  }
  return out;
}

/// values(j) = J(column j of `points`) for its first n columns: one call of a BlockCost, or
/// one call per point of a PointCost (through `w`, so the cost gets a `const Vector<Dim>&`).
template <int Dim, class Cost>
void score(Cost& c, const snr::PointBlock<Dim>& points, Index n, Eigen::VectorXd& values,
           Vector<Dim>& w) {
  if constexpr (snr::BlockCost<Cost, Dim>) {
    auto head = values.head(n);
    c(Eigen::Ref<const snr::PointBlock<Dim>>(points.leftCols(n)),
      Eigen::Ref<Eigen::VectorXd>(head));
  } else {
    for (Index j = 0; j < n; ++j) {
      w = points.col(j);
      values(j) = static_cast<double>(c(std::as_const(w)));
    }
  }
}

/// Adds the controls h_i of a block's m samples (the first m columns of `h`) to `sum`, their
/// products h_i h_i^T to the upper triangle of `products` (the sums are symmetric; the caller
/// fills in the rest) and h_i t_i^T to `cross` for every scale k (t_i of scale k is column
/// i * scales + k of `t`). Every entry gets the terms of the per-sample updates in draw order,
/// so the sums are the same to the bit. Looping over the samples inside each group of entries
/// keeps the partial sums in registers instead of loading and storing all of them per sample;
/// the groups (the columns c and K - 1 - c of the triangle; all T columns of a scale in `cross`
/// when K T <= 24, else one) are long enough that the additions do not wait on each other.
template <int K, int T>
void accumulate_controls(const Eigen::Matrix<double, K, Eigen::Dynamic>& h,
                         const Eigen::Matrix<double, T, Eigen::Dynamic>& t, Index m,
                         Eigen::Matrix<double, K, 1>& sum, Eigen::Matrix<double, K, K>& products,
                         Eigen::Matrix<double, K, Eigen::Dynamic>& cross) {
  Eigen::Matrix<double, K, 1> partial = sum;
  for (Index i = 0; i < m; ++i)
    partial += h.col(i);
  sum = partial;
  [&]<int... Pair>(std::integer_sequence<int, Pair...>) {
    (
        [&] {
          constexpr int kLeft = Pair;
          constexpr int kRight = K - 1 - Pair;
          Eigen::Matrix<double, kLeft + 1, 1> left = products.col(kLeft).template head<kLeft + 1>();
          Eigen::Matrix<double, kRight + 1, 1> right =
              products.col(kRight).template head<kRight + 1>();
          for (Index i = 0; i < m; ++i) {
            if constexpr (kLeft < kRight)
              left += h.col(i).template head<kLeft + 1>() * h(kLeft, i);
            right += h.col(i).template head<kRight + 1>() * h(kRight, i);
          }
          if constexpr (kLeft < kRight)
            products.col(kLeft).template head<kLeft + 1>() = left;
          products.col(kRight).template head<kRight + 1>() = right;
        }(),
        ...);
  }
  (std::make_integer_sequence<int, (K + 1) / 2>{});
  constexpr int kGroup = K * T <= 24 ? T : 1;  // columns of `cross` per pass
  const Index scales = cross.cols() / T;
  for (Index k = 0; k < scales; ++k) {
    for (Index j = 0; j < T; j += kGroup) {
      Eigen::Matrix<double, K, kGroup> group = cross.template middleCols<kGroup>(k * T + j);
      for (Index i = 0; i < m; ++i)
        group.noalias() += h.col(i) * t.template block<kGroup, 1>(j, i * scales + k).transpose();
      cross.template middleCols<kGroup>(k * T + j) = group;
    }
  }
}

/// What every batch of monte_carlo_sweep() shares.
template <int Dim>
struct SweepSetup {
  Vector<Dim> center;
  Vector<Dim> direction;  // the unit gradient
  std::vector<double> scales;
  double baseline = 0.0;
  bool draw_noise = false;
  Index block = 256;
};

/// The sums of one batch of `count` draws from `s` and `rng`, with K control variates (0: none)
/// and the noise integrated (Exact) or drawn. Every size that does not depend on the scales is
/// fixed at compile time, so the per-sample accumulation vectorises. The draws are taken a block
/// at a time, their points scored together (score()), then accumulated sample by sample in
/// draw order: the sums do not depend on the block size or on the cost's form.
template <int K, bool Exact, Sampler S, class Cost>
SweepSums sweep_batch(const SweepSetup<S::Dim>& setup, const Controls<control_count<S>>* controls,
                      S s, Cost c, Rng rng, std::uint64_t count) {
  constexpr int Dim = S::Dim;
  constexpr int T = Exact ? 4 : 6;  // scalar targets per scale
  constexpr int V = Exact ? 1 : 2;  // vector targets per scale
  // Locals of this frame (not references into `setup`), so the compiler can keep them in
  // registers.
  const NormalZiggurat& normal = normal_ziggurat();
  const Vector<Dim> center = setup.center;
  const Vector<Dim> along_unit = setup.direction;
  const std::vector<double> scale = setup.scales;
  const double baseline = setup.baseline;
  const bool draw_noise = setup.draw_noise;
  // No larger than the batch: the buffers below are all a batch allocates.
  const auto block =
      static_cast<Index>(std::min<std::uint64_t>(static_cast<std::uint64_t>(setup.block), count));
  const Index dim = center.size();
  const auto scale_count = static_cast<Index>(scale.size());
  Eigen::Matrix<double, T, Eigen::Dynamic> targets =
      Eigen::Matrix<double, T, Eigen::Dynamic>::Zero(T, scale_count);
  Eigen::Matrix<double, Dim, Eigen::Dynamic> update =
      Eigen::Matrix<double, Dim, Eigen::Dynamic>::Zero(dim, V * scale_count);
  Eigen::Matrix<double, K, 1> control_sum = Eigen::Matrix<double, K, 1>::Zero();
  Eigen::Matrix<double, K, K> control_products = Eigen::Matrix<double, K, K>::Zero();
  Eigen::Matrix<double, K, Eigen::Dynamic> cross =
      Eigen::Matrix<double, K, Eigen::Dynamic>::Zero(K, T * scale_count);
  snr::PointBlock<Dim> z(dim, block);
  Eigen::VectorXd noise(block);
  Eigen::VectorXd along(block);
  Eigen::VectorXd sq_norm(block);
  snr::PointBlock<Dim> points(dim, block * scale_count);
  Eigen::VectorXd values(block * scale_count);
  Vector<Dim> draw(dim);
  Vector<Dim> w(dim);
  // The controls and targets of the block's samples (none without controls), summed after each
  // block by accumulate_controls().
  Eigen::Matrix<double, K, Eigen::Dynamic> h_block(K, K > 0 ? block : 0);
  Eigen::Matrix<double, T, Eigen::Dynamic> t_block(T, K > 0 ? block * scale_count : 0);
  Eigen::Matrix<double, T, 1> t;
  for (std::uint64_t done = 0; done < count;) {
    const auto m = static_cast<Index>(std::min<std::uint64_t>(block, count - done));
    for (Index i = 0; i < m; ++i) {
      s.draw(rng, draw);
      noise(i) = draw_noise ? standard_normal(rng, normal) : 0.0;
      along(i) = along_unit.dot(draw);
      sq_norm(i) = draw.squaredNorm();
      z.col(i) = draw;
      for (Index k = 0; k < scale_count; ++k)
        points.col(i * scale_count + k).noalias() =
            center + scale[static_cast<std::size_t>(k)] * z.col(i);
    }
    score(c, points, m * scale_count, values, w);
    for (Index i = 0; i < m; ++i) {
      const double v = noise(i);
      const double along1 = along(i);
      const double across1 = sq_norm(i) - along1 * along1;
      if constexpr (K > 0)
        (*controls)(along1, sq_norm(i), h_block.col(i));
      for (Index k = 0; k < scale_count; ++k) {
        const double sk = scale[static_cast<std::size_t>(k)];
        const double y = values(i * scale_count + k) - baseline;
        const double a2 = sk * sk * along1 * along1;
        const double p = sk * sk * across1;
        const double y2 = y * y;
        if constexpr (Exact) {
          t << y2 * a2, a2, y2 * p, p;
          update.col(k).noalias() += (y * sk) * z.col(i);
        } else {
          t << y2 * a2, y * v * a2, v * v * a2, y2 * p, y * v * p, v * v * p;
          update.col(2 * k).noalias() += (y * sk) * z.col(i);
          update.col(2 * k + 1).noalias() += (v * sk) * z.col(i);
        }
        targets.col(k) += t;
        if constexpr (K > 0)
          t_block.col(i * scale_count + k) = t;
      }
    }
    if constexpr (K > 0)
      accumulate_controls(h_block, t_block, m, control_sum, control_products, cross);
    done += static_cast<std::uint64_t>(m);
  }
  SweepSums sums(T, V, dim, scale_count, K);
  sums.count = static_cast<double>(count);
  sums.targets = targets;
  sums.update = update;
  if constexpr (K > 0) {
    sums.controls = control_sum;
    control_products.template triangularView<Eigen::StrictlyLower>() = control_products.transpose();
    sums.control_products = control_products;
    sums.cross = cross;
  }
  return sums;
}

#if WPG_SNR_AVX512

/// sweep_batch() with AVX-512: the same targets, controls and sums, for the shell and the
/// Gaussian, from float32 Box-Muller normals (NormalLanes) and vectorised across samples. A block's
/// draws are rows of samples (z_d of every sample, then along, |z|^2, the controls h, the targets t
/// and the update coefficients), and every sum is a product of two rows (accumulate_products())
/// with eight partial sums, one per lane (sample index mod 8), added up at the end of the batch
/// in lane order. The block is rounded up to a multiple of 16 samples (one step of the normal
/// lanes), so the sums depend on neither the block size nor the cost's form; they do differ
/// from sweep_batch()'s, whose normals are other draws.
template <int K, bool Exact, Sampler S, class Cost>
[[gnu::target("avx512f")]] SweepSums sweep_batch_avx512(const SweepSetup<S::Dim>& setup,
                                                        const Controls<control_count<S>>* controls,
                                                        S s, Cost c, Rng rng, std::uint64_t count) {
  constexpr int Dim = S::Dim;
  constexpr int T = Exact ? 4 : 6;
  constexpr int V = Exact ? 1 : 2;
  constexpr bool kShell = std::same_as<S, ShellSampler<Dim>>;
  const Index dim = Dim == Dynamic ? s.dim() : Index{Dim};  // a constant the loops unroll by
  double magnitude = 0.0;
  if constexpr (kShell)
    magnitude = s.radius();
  else
    magnitude = s.sigma();
  const Vector<Dim> center = setup.center;
  const Vector<Dim> along_unit = setup.direction;
  const std::vector<double> scale = setup.scales;
  const auto scale_count = static_cast<Index>(scale.size());
  const double baseline = setup.baseline;
  const bool draw_noise = setup.draw_noise;
  const std::uint64_t wanted =
      std::min<std::uint64_t>(static_cast<std::uint64_t>(setup.block), count);
  const auto block = static_cast<Index>((wanted + 15) / 16 * 16);
  // The rows' spacing: a block and two cache lines, so that the rows of a block of 2^k samples
  // do not map onto the same few sets of the L1 cache (rows of 2048 bytes would put rows r and
  // r + 2 into the same sets, and the Gaussian reads 20 rows at once).
  const Index stride = block + 16;

  // Rows of `block` samples, `stride` apart: the normals (float32 values) of z_0 .. z_{dim-1},
  // then v; z; along and |z|^2; then x = [h_0 .. h_{K-1}, t of scale 0, ..., t of scale S-1];
  // then the update coefficients u = [y s_0 (, v s_0), y s_1, ...].
  const Index normal_rows = dim + (draw_noise ? 1 : 0);
  const Index target_rows = T * scale_count;
  const Index x_rows = K + target_rows;
  const Index u_rows = V * scale_count;
  // The lane sums (eight per entry): x_j (the sums of h and t), x_p x_q for every control p and
  // q >= p (h h^T and h t^T), and u_j z_d.
  const Index x_sums = x_rows + K * target_rows + K * (K + 1) / 2;
  const Index products = x_sums + u_rows * dim;
  // Everything in one buffer whose rows start on a cache line (`stride` is a multiple of 8
  // doubles): with the rows where malloc put them, most 64-byte loads straddled two lines,
  // which made the Gaussian's batches 30 % slower in about half of the calls.
  const Index row_count = normal_rows + dim + 2 + x_rows + u_rows;
  std::vector<double> buffer(
      static_cast<std::size_t>(row_count * stride + block * scale_count + 8 * products + 8), 0.0);
  double* const normals =
      buffer.data() + (8 - (reinterpret_cast<std::uintptr_t>(buffer.data()) / 8) % 8) % 8;
  double* const z = normals + normal_rows * stride;
  double* const along = z + dim * stride;
  double* const sq_norm = along + stride;
  double* const x = sq_norm + stride;
  double* const u = x + x_rows * stride;
  double* const values = u + u_rows * stride;
  double* const lanes = values + block * scale_count;

  snr::PointBlock<Dim> points(dim, snr::BlockCost<Cost, Dim> ? block * scale_count : 0);
  Vector<Dim> w(dim);
  NormalLanes normal(rng);
  for (std::uint64_t done = 0; done < count;) {
    const auto m = static_cast<Index>(std::min<std::uint64_t>(block, count - done));
    const Index groups = (m + 7) / 8;  // of eight samples
    normal.fill(normals, stride, normal_rows, (m + 15) / 16);
    for (Index g = 0; g < groups; ++g) {
      const Index i = 8 * g;
      F64x8 factor = broadcast8(magnitude);
      if constexpr (kShell) {
        F64x8 norm_sq{};
        for (Index d = 0; d < dim; ++d) {
          const F64x8 n = load8(normals + d * stride + i);
          norm_sq += n * n;
        }
        // A zero draw (probability about 2^(-23 dim) per sample) is drawn again from `rng`: the
        // only event after which the sums would depend on the block size.
        for (unsigned zero = any_zero8(norm_sq); zero != 0; zero &= zero - 1) {
          const int l = __builtin_ctz(zero);
          while (norm_sq[l] == 0.0) {
            double redrawn = 0.0;
            for (Index d = 0; d < dim; ++d) {
              const double n = static_cast<double>(static_cast<float>(standard_normal(rng)));
              normals[d * stride + i + l] = n;
              redrawn += n * n;
            }
            norm_sq[l] = redrawn;
          }
        }
        factor = magnitude / sqrt8(norm_sq);
      }
      F64x8 a{};
      F64x8 r = kShell ? broadcast8(magnitude * magnitude) : F64x8{};  // the shell's |z|^2 is r^2
      for (Index d = 0; d < dim; ++d) {
        const F64x8 zd = load8(normals + d * stride + i) * factor;
        store8(z + d * stride + i, zd);
        a += along_unit(d) * zd;
        if constexpr (!kShell)
          r += zd * zd;
      }
      store8(along + i, a);
      store8(sq_norm + i, r);
    }
    // The points w0 + s_k z_i, scored as score() does: straight from the rows for a PointCost.
    for (Index i = 0; i < m; ++i) {
      for (Index k = 0; k < scale_count; ++k) {
        const double sk = scale[static_cast<std::size_t>(k)];
        if constexpr (snr::BlockCost<Cost, Dim>) {
          for (Index d = 0; d < dim; ++d)
            points(d, i * scale_count + k) = center(d) + sk * z[d * stride + i];
        } else {
          for (Index d = 0; d < dim; ++d)
            w(d) = center(d) + sk * z[d * stride + i];
          values[i * scale_count + k] = static_cast<double>(c(std::as_const(w)));
        }
      }
    }
    if constexpr (snr::BlockCost<Cost, Dim>) {
      c(Eigen::Ref<const snr::PointBlock<Dim>>(points.leftCols(m * scale_count)),
        Eigen::Ref<Eigen::VectorXd>(Eigen::Map<Eigen::VectorXd>(values, m * scale_count)));
    }

    for (Index g = 0; g < groups; ++g) {
      const Index i = 8 * g;
      const F64x8 a1 = load8(along + i);
      const F64x8 r1 = load8(sq_norm + i);
      const F64x8 across1 = r1 - a1 * a1;
      if constexpr (K > 0) {
        const F64x8 a = a1 * controls->along_scale;
        const F64x8 a2 = a * a;
        const F64x8 a3 = a2 * a;
        const F64x8 a4 = a2 * a2;
        double* h = x + i;
        store8(h, a);
        store8(h + stride, a3);
        store8(h + 2 * stride, a2 - 1.0);
        store8(h + 3 * stride, a4 - controls->a4_mean);
        if constexpr (K == 15) {
          const F64x8 rr = r1 * controls->radial_scale;
          const F64x8 rr2 = rr * rr;
          store8(h + 4 * stride, a * rr);
          store8(h + 5 * stride, rr - 1.0);
          store8(h + 6 * stride, rr2 - controls->kappa);
          store8(h + 7 * stride, a2 * rr - controls->kappa);
          store8(h + 8 * stride, a4 * a);
          store8(h + 9 * stride, a4 * a2 - controls->a6_mean);
          store8(h + 10 * stride, a3 * rr);
          store8(h + 11 * stride, a4 * rr - controls->a4_r_mean);
          store8(h + 12 * stride, a * rr2);
          store8(h + 13 * stride, a2 * rr2 - controls->kappa3);
          store8(h + 14 * stride, rr2 * rr - controls->kappa3);
        }
      }
      const F64x8 v = draw_noise ? load8(normals + dim * stride + i) : F64x8{};
      for (Index k = 0; k < scale_count; ++k) {
        const double sk = scale[static_cast<std::size_t>(k)];
        F64x8 y;
        if (scale_count == 1) {
          y = load8(values + i) - baseline;
        } else {
          for (int l = 0; l < 8; ++l)
            y[l] = values[(i + l) * scale_count + k] - baseline;
        }
        const F64x8 a2 = (sk * sk) * (a1 * a1);
        const F64x8 p = (sk * sk) * across1;
        const F64x8 y2 = y * y;
        double* t = x + (K + T * k) * stride + i;
        if constexpr (Exact) {
          store8(t, y2 * a2);
          store8(t + stride, a2);
          store8(t + 2 * stride, y2 * p);
          store8(t + 3 * stride, p);
          store8(u + k * stride + i, y * sk);
        } else {
          store8(t, y2 * a2);
          store8(t + stride, y * v * a2);
          store8(t + 2 * stride, v * v * a2);
          store8(t + 3 * stride, y2 * p);
          store8(t + 4 * stride, y * v * p);
          store8(t + 5 * stride, v * v * p);
          store8(u + 2 * k * stride + i, y * sk);
          store8(u + (2 * k + 1) * stride + i, v * sk);
        }
      }
    }
    // Samples m .. 8 groups - 1 of the last block add nothing.
    for (Index j = 0; j < x_rows + u_rows; ++j)
      std::fill(x + j * stride + m, x + j * stride + 8 * groups, 0.0);

    double* acc = lanes;
    accumulate_products(nullptr, x, stride, x_rows, groups, acc);
    acc += 8 * x_rows;
    for (Index p = 0; p < K; ++p) {
      accumulate_products(x + p * stride, x + p * stride, stride, x_rows - p, groups, acc);
      acc += 8 * (x_rows - p);
    }
    for (Index j = 0; j < u_rows; ++j) {
      accumulate_products(u + j * stride, z, stride, dim, groups, acc);
      acc += 8 * dim;
    }
    done += static_cast<std::uint64_t>(m);
  }

  // The lanes in order, then the sums in sweep_batch()'s layout.
  std::vector<double> total(static_cast<std::size_t>(products));
  for (std::size_t q = 0; q < total.size(); ++q) {
    double sum = 0.0;
    for (std::size_t l = 0; l < 8; ++l)
      sum += lanes[8 * q + l];
    total[q] = sum;
  }
  SweepSums sums(T, V, dim, scale_count, K);
  sums.count = static_cast<double>(count);
  const double* at = total.data();
  for (Index p = 0; p < K; ++p)
    sums.controls(p) = at[p];
  for (Index j = 0; j < target_rows; ++j)
    sums.targets(j % T, j / T) = at[K + j];
  at += x_rows;
  for (Index p = 0; p < K; ++p) {
    for (Index q = p; q < K; ++q)
      sums.control_products(p, q) = sums.control_products(q, p) = at[q - p];
    for (Index j = 0; j < target_rows; ++j)
      sums.cross(p, j) = at[K - p + j];
    at += x_rows - p;
  }
  for (Index j = 0; j < u_rows; ++j) {
    for (Index d = 0; d < dim; ++d)
      sums.update(d, j) = at[d];
    at += dim;
  }
  return sums;
}

#endif  // WPG_SNR_AVX512

}  // namespace wpg::detail

namespace wpg::snr {

/// Estimates the SNR of paper eq. (5) on a whole grid in one pass: the sampler's draws z scaled
/// by every `scales[k]` (z -> s_k z: the radius of a unit shell, the RMS magnitude of a Gaussian
/// of RMS 1) and every noise level `noise_stds[j]`, all from the same draws and, with drawn
/// noise, the same v (common random numbers). Each cell is as calibrated as a separate
/// monte_carlo() run, but the errors of neighbouring cells are correlated (docs/snr.md).
///
/// The update of a cell is dw = -(J(w0 + s_k z) + sigma_j v - b) s_k z. The cost is evaluated
/// once per draw and scale; the noise levels cost nothing more. `params.noise_std` must be 0
/// (the levels are `noise_stds`); everything else is as for monte_carlo(): the batch-means
/// jackknife interval (which refits the control variates on every leave-one-batch-out set),
/// `exact_noise`, `control_variates`, threads, bit-identical for any thread count.
///
/// Throws InvalidArgument as monte_carlo() does, for an empty, non-finite or non-positive
/// scale, an empty or negative noise list, and control variates for a sampler without known
/// moments (no `isotropic_moments()` overload).
template <Sampler S, CostFunction<S::Dim> Cost>
SweepResult monte_carlo_sweep(const S& sampler, const Cost& cost, const Vector<S::Dim>& w0,
                              std::vector<double> scales, std::vector<double> noise_stds,
                              const MonteCarloParams<S::Dim>& params = {}) {
  static_assert(std::copy_constructible<S>, "monte_carlo copies the sampler for every batch");
  constexpr int Dim = S::Dim;
  constexpr const char* kWho = "snr::monte_carlo";
  const Index dim = sampler.dim();
  if (dim < 2)
    detail::fail(kWho, "sampler dim",
                 ">= 2 (the SNR needs a direction perpendicular to the gradient)", dim);
  if (w0.size() != dim)
    detail::fail(kWho, "w0 size", "the sampler's dimension " + std::to_string(dim), w0.size());
  detail::require_all_finite(kWho, "w0", w0);
  params.validate(dim);
  if (params.noise_std != 0.0)
    detail::fail(kWho, "params.noise_std", "0 in a sweep (give the levels as noise_stds)",
                 params.noise_std);
  if (scales.empty())
    detail::fail(kWho, "scales", "at least one", 0);
  for (const double s : scales)
    detail::require_positive(kWho, "scale", s);
  if (noise_stds.empty())
    detail::fail(kWho, "noise_stds", "at least one", 0);
  for (const double sd : noise_stds)
    detail::require_non_negative(kWho, "noise std", sd);
  const bool simd = params.kernel == Kernel::avx512 ||
                    (params.kernel == Kernel::automatic && avx512_applies<S>());
  if (params.kernel == Kernel::avx512 && !avx512_applies<S>()) {
    throw InvalidArgument(std::string("snr::monte_carlo: params.kernel = avx512 needs ") +
                          (!detail::kAvx512Sampler<S> ? "a ShellSampler or a GaussianSampler"
                           : WPG_SNR_AVX512           ? "a CPU with AVX-512F"
                                                      : "a build by GCC for x86-64") +
                          "; use Kernel::automatic or Kernel::portable");
  }
  constexpr int kControls = detail::control_count<S>;
  std::optional<detail::Controls<kControls>> controls;
  if (params.control_variates) {
    if constexpr (requires { isotropic_moments(sampler); }) {
      controls.emplace(isotropic_moments(sampler), dim);
    } else {
      throw InvalidArgument(
          "snr::monte_carlo: control_variates needs the sampler's moments (an "
          "isotropic_moments() overload: GaussianSampler, ShellSampler, Antithetic of either); "
          "set control_variates = false for this sampler");
    }
  }

  // The points the set-up scores, in one call of a BlockCost: the finite-difference gradient's
  // w0 + step e_i and w0 - step e_i for every i (unless the gradient is given), then w0 (unless
  // the baseline is given).
  Cost center_cost = cost;
  const Index fd_points = params.gradient ? 0 : 2 * dim;
  const Index setup_points = fd_points + (params.baseline ? 0 : 1);
  PointBlock<Dim> points = w0.replicate(1, setup_points);
  std::vector<double> steps(static_cast<std::size_t>(dim));
  for (Index i = 0; i < dim && fd_points > 0; ++i) {
    const double step = params.fd_step * std::max(1.0, std::abs(w0(i)));
    steps[static_cast<std::size_t>(i)] = step;
    points(i, 2 * i) = w0(i) + step;
    points(i, 2 * i + 1) = w0(i) - step;
  }
  Eigen::VectorXd values(setup_points);
  Vector<Dim> w(dim);
  if (setup_points > 0)
    detail::score(center_cost, points, setup_points, values, w);
  Vector<Dim> gradient;
  if (params.gradient) {
    gradient = *params.gradient;
  } else {
    gradient.resize(dim);
    for (Index i = 0; i < dim; ++i)
      gradient(i) =
          (values(2 * i) - values(2 * i + 1)) / (2.0 * steps[static_cast<std::size_t>(i)]);
    detail::require_all_finite(kWho, "finite-difference gradient", gradient);
  }
  const double gradient_norm = gradient.norm();
  if (!(gradient_norm > 0.0)) {
    detail::fail(kWho, params.gradient ? "gradient norm" : "finite-difference gradient norm",
                 "> 0 (the SNR of eq. (5) is undefined at a zero gradient)", gradient_norm);
  }
  // GCC 12 may see the payload of an empty std::optional read here when a caller's params are
  // inlined (the false positive of GCC PR 80635).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
  const double baseline = params.baseline ? *params.baseline : values(fd_points);
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
  detail::require_finite(kWho, "baseline J(w0)", baseline);

  const bool exact_noise = params.exact_noise;
  const detail::SweepSetup<Dim> setup{
      .center = w0,
      .direction = gradient / gradient_norm,
      .scales = scales,
      .baseline = baseline,
      .draw_noise = !exact_noise && std::any_of(noise_stds.begin(), noise_stds.end(),
                                                [](double sd) { return sd > 0.0; }),
      .block = params.block};
  const Index per_scale = exact_noise ? 4 : 6;
  const Index vectors = exact_noise ? 1 : 2;
  const auto scale_count = static_cast<Index>(scales.size());
  const detail::SweepSums zero(per_scale, vectors, dim, scale_count, controls ? kControls : 0);

  const auto batch_count = static_cast<std::size_t>(params.batches);
  std::vector<detail::SweepSums> batches(batch_count, zero);
  std::vector<std::uint64_t> counts(batch_count);
  std::vector<Rng> streams;
  streams.reserve(batch_count);
  Rng stream(params.seed);
  for (std::size_t k = 0; k < batch_count; ++k) {
    streams.push_back(stream);
    stream.jump();
    const std::uint64_t base = params.samples / batch_count;
    counts[k] = base + (k < params.samples % batch_count ? 1 : 0);
  }

  // One batch, from copies of the sampler and the cost and its own stream, with the loop chosen
  // at compile time for the modes.
  const detail::Controls<kControls>* fit = controls ? &*controls : nullptr;
  auto run_batch = [&](std::size_t b) {
    auto run = [&]<int K, bool Exact>() {
#if WPG_SNR_AVX512
      if constexpr (detail::kAvx512Sampler<S>) {
        if (simd) {
          batches[b] = detail::sweep_batch_avx512<K, Exact>(setup, fit, sampler, cost, streams[b],
                                                            counts[b]);
          return;
        }
      }
#endif
      batches[b] = detail::sweep_batch<K, Exact>(setup, fit, sampler, cost, streams[b], counts[b]);
    };
    if (fit && exact_noise)
      run.template operator()<kControls, true>();
    else if (fit)
      run.template operator()<kControls, false>();
    else if (exact_noise)
      run.template operator()<0, true>();
    else
      run.template operator()<0, false>();
  };

  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (std::size_t k = next++; k < batch_count; k = next++) {
      try {
        run_batch(k);
      } catch (...) {
        const std::lock_guard lock(error_mutex);
        if (!error)
          error = std::current_exception();
        next = batch_count;
      }
    }
  };
  {
    const unsigned extra =
        std::min<unsigned>(params.threads, static_cast<unsigned>(batch_count)) - 1;
    std::vector<std::jthread> pool;
    pool.reserve(extra);
    for (unsigned t = 0; t < extra; ++t)
      pool.emplace_back(worker);
    worker();
  }  // joins
  if (error)
    std::rethrow_exception(error);

  // Pool in batch order (deterministic), then the jackknife over leave-one-batch-out estimates.
  detail::SweepSums total = zero;
  for (const auto& b : batches)
    total += b;
  const std::vector<UpdatePower> powers = detail::sweep_powers(total, noise_stds, exact_noise);
  const std::size_t cell_count = powers.size();
  std::vector<double> mean_snr(cell_count, 0.0);
  std::vector<double> mean_about(cell_count, 0.0);
  std::vector<std::vector<std::pair<double, double>>> leave_out(batch_count);
  const double batches_d = static_cast<double>(batch_count);
  for (std::size_t b = 0; b < batch_count; ++b) {
    const std::vector<UpdatePower> p =
        detail::sweep_powers(total - batches[b], noise_stds, exact_noise);
    leave_out[b].resize(cell_count);
    for (std::size_t c = 0; c < cell_count; ++c) {
      leave_out[b][c] = {snr::snr(p[c]), snr_about_mean(p[c])};
      mean_snr[c] += leave_out[b][c].first / batches_d;
      mean_about[c] += leave_out[b][c].second / batches_d;
    }
  }
  const double jack = (batches_d - 1.0) / batches_d;
  auto estimate = [&](double value, double variance) {
    const double se = std::sqrt(jack * variance);
    return Estimate{.value = value,
                    .standard_error = se,
                    .low = value - params.interval_z * se,
                    .high = value + params.interval_z * se};
  };
  SweepResult result{.scales = std::move(scales), .noise_stds = std::move(noise_stds), .cells = {}};
  result.cells.reserve(cell_count);
  for (std::size_t c = 0; c < cell_count; ++c) {
    double var_snr = 0.0;
    double var_about = 0.0;
    for (std::size_t b = 0; b < batch_count; ++b) {
      var_snr += (leave_out[b][c].first - mean_snr[c]) * (leave_out[b][c].first - mean_snr[c]);
      var_about +=
          (leave_out[b][c].second - mean_about[c]) * (leave_out[b][c].second - mean_about[c]);
    }
    result.cells.push_back({.snr = estimate(snr::snr(powers[c]), var_snr),
                            .snr_about_mean = estimate(snr_about_mean(powers[c]), var_about),
                            .power = powers[c],
                            .samples = params.samples,
                            .kernel = simd ? Kernel::avx512 : Kernel::portable});
  }
  return result;
}

/// Estimates the SNR of the update dw = -eta (J(w0 + z) + v - b) z at w0 (paper eqs. (5), (6),
/// (13)) from `params.samples` draws of `sampler`, v ~ N(0, noise_std^2).
///
/// The power along and across the true gradient are sample means, so eta cancels. The interval
/// is by batch means: the jackknife over the `batches` batch sums, which is valid for samplers
/// that correlate consecutive draws (Antithetic) as long as a batch is much longer than that
/// correlation. Every batch starts from a copy of `sampler` and of `cost` and from its own RNG
/// stream, so the result is bit-identical for any number of threads. `cost` is called as
/// `cost(w)` with a `const Vector<S::Dim>&`, concurrently on copies when threads > 1. Nothing is
/// allocated per sample. `params.exact_noise` and `params.control_variates` reduce the variance
/// (docs/snr.md, "Variance reduction"). This is monte_carlo_sweep() with one scale (1) and one
/// noise level.
///
/// Throws InvalidArgument for a sampler of dimension < 2, a w0 of the wrong size or not finite,
/// bad params, and a gradient (given or finite-difference) that is not finite or is zero.
template <Sampler S, CostFunction<S::Dim> Cost>
MonteCarloResult monte_carlo(const S& sampler, const Cost& cost, const Vector<S::Dim>& w0,
                             const MonteCarloParams<S::Dim>& params = {}) {
  params.validate(sampler.dim());
  MonteCarloParams<S::Dim> sweep = params;
  sweep.noise_std = 0.0;
  return monte_carlo_sweep(sampler, cost, w0, {1.0}, {params.noise_std}, sweep).cells.front();
}

}  // namespace wpg::snr
