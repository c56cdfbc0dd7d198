// wpg-learn: learns the heave stroke of the heaving plate (paper sec. 6) on a rig, by weight
// perturbation on the inverse cost of transport. Defaults are the paper's final configuration
// (wpg::StrokeLearningParams): shell sampling, one-flap online trials, from a smoothed square
// wave, with the shell radius at 10 % of |w| rather than the rig's 4 % because MockPlate's
// one-flap rewards are noisier (docs/learning.md).
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <spawn.h>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <system_error>
#include <tuple>
#include <type_traits>
#include <unistd.h>
#include <utility>
#include <vector>

#include "wpg_tool.hpp"
#include <wpg/driver.hpp>
#include <wpg/wpg.hpp>

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string rig = "mock";
  std::string sampler = "shell";
  double radius = wpg::StrokeLearningParams{}.radius_fraction;
  std::string radius_text = wpg::detail::to_text(radius);  // --radius: a fraction or auto
  bool auto_radius = false;  // --radius auto: radius is then --radius-init
  double radius_init = wpg::StrokeLearningParams{}.radius_fraction;
  bool normalize_reward = false;  // on with --radius auto
  double sigma = 0.0;             // 0: matched to the radius, radius / sqrt(5)
  double learning_rate = wpg::StrokeLearningParams{}.learning_rate;
  std::string baseline = "moving-average";
  std::uint64_t trials = 400;
  int periods_per_trial = 1;
  int settling_periods = 0;
  double amplitude = 0.03;
  double period = 1.0;
  std::string init = "square";
  std::uint64_t seed = 1;
  std::string log = "out/learn/log.csv";
  std::string checkpoint;  // default: <log>.ckpt
  bool resume = false;
  bool overwrite = false;
  bool durable = false;  // always on with a real rig
  std::string plot_dir;
  std::uint64_t plot_every = 0;  // 0: plot only at the end
  bool quiet = false;
  std::string policy = "spline";  // spline, base-waveforms or fourier:K
  std::string learn_period;       // MIN:MAX [s]; empty: the period is fixed
  std::string learn_amplitude;    // MIN:MAX [m]; empty: the amplitude is fixed
  double trace_decay = 0.0;
  double mock_noise_scale = 1.0;
  bool truth = false;
  std::uint64_t eval_every = 0;

  /// The simulated plate of --rig mock.
  wpg::MockPlateParams mock() const { return {.seed = seed, .noise_scale = mock_noise_scale}; }

  /// The settings a checkpoint must agree with to be resumed: everything but the file names, the
  /// output options, the trial budget and the rig's address (a rig may come back at another port
  /// or pty; the checkpoint itself tells a simulated plate's state from a real rig's). Doubles
  /// are written in shortest round-trip form, so settings that differ in any digit differ here.
  std::string fingerprint() const {
    using wpg::detail::to_text;
    std::ostringstream os;
    os << "sampler=" << sampler << " radius=" << (auto_radius ? "auto:" : "") << to_text(radius)
       << " sigma=" << to_text(sigma) << " eta=" << to_text(learning_rate)
       << " baseline=" << baseline << " k=" << periods_per_trial << " s=" << settling_periods
       << " A=" << to_text(amplitude) << " T=" << to_text(period) << " init=" << init
       << " seed=" << seed;
    // The newer settings only when set, so that a checkpoint of before them still resumes.
    if (policy != "spline")
      os << " policy=" << policy;
    if (!learn_period.empty())
      os << " learn-period=" << learn_period;
    if (!learn_amplitude.empty())
      os << " learn-amplitude=" << learn_amplitude;
    if (trace_decay > 0.0)
      os << " trace-decay=" << to_text(trace_decay);
    if (mock_noise_scale != 1.0)
      os << " noise_scale=" << to_text(mock_noise_scale);
    if (eval_every > 0)
      os << " eval_every=" << eval_every;
    if (truth)
      os << " truth";
    if (normalize_reward)
      os << " normalize_reward";
    return os.str();
  }
};

/// Thrown for a bad flag value found after parsing; main() turns it into exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The initial parameters of `policy` that --init names: one of its presets, or its own number
/// of numbers.
template <class P>
typename P::Parameters parse_init(const std::string& init, const P& policy) {
  if (init == "square")
    return policy.square();
  if (init == "sine")
    return policy.sine();
  if (init == "triangle")
    return policy.triangle();
  const auto n = static_cast<std::size_t>(policy.dimension());
  const std::string count = n == 5 ? "five" : std::to_string(n);
  std::string names;
  for (std::size_t i = 1; i <= n; ++i)
    names += (i > 1 ? ",W" : "W") + std::to_string(i);
  std::vector<std::string> items(1);  // split at every comma, keeping empty items
  for (char c : init) {
    if (c == ',')
      items.emplace_back();
    else
      items.back() += c;
  }
  if (items.size() != n) {
    throw UsageError("--init: expected square, sine, triangle or " + count + " numbers " + names +
                     " (got '" + init + "')");
  }
  typename P::Parameters w(policy.dimension());
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const std::string& item = items[static_cast<std::size_t>(i)];
    // from_chars, not stod: stod refuses a subnormal such as 1e-320 as out of range.
    const auto [end, error] = std::from_chars(item.data(), item.data() + item.size(), w(i));
    if (error != std::errc{} || end != item.data() + item.size()) {
      throw UsageError("--init: '" + item + "' in '" + init + "' is not a number; expected " +
                       names);
    }
  }
  if (!w.allFinite() || (w.array() == 0.0).all()) {
    throw UsageError("--init: the " + count + " numbers must be finite and not all zero");
  }
  return w;
}

/// --learn-period or --learn-amplitude: MIN:MAX with 0 < MIN < MAX; empty: not learned.
std::optional<wpg::Bounds> parse_bounds(const char* flag, const std::string& text) {
  if (text.empty())
    return std::nullopt;
  const std::size_t colon = text.find(':');
  const auto number = [](const std::string& item, double& value) {
    const auto [end, error] = std::from_chars(item.data(), item.data() + item.size(), value);
    return !item.empty() && error == std::errc{} && end == item.data() + item.size() &&
           std::isfinite(value);
  };
  wpg::Bounds b;
  if (colon == std::string::npos || !number(text.substr(0, colon), b.min) ||
      !number(text.substr(colon + 1), b.max) || !(b.min > 0.0 && b.max > b.min)) {
    throw UsageError(std::string(flag) + ": expected MIN:MAX with 0 < MIN < MAX (got '" + text +
                     "')");
  }
  return b;
}

/// The number of harmonics K of --policy fourier:K, or 0 for another policy.
int parse_harmonics(const std::string& policy) {
  if (policy == "spline" || policy == "base-waveforms")
    return 0;
  const std::string prefix = "fourier:";
  int k = 0;
  if (policy.rfind(prefix, 0) == 0) {
    const char* begin = policy.data() + prefix.size();
    const char* end = policy.data() + policy.size();
    const auto [last, error] = std::from_chars(begin, end, k);
    if (error == std::errc{} && last == end && k >= 1 && k <= 64)
      return k;
  }
  throw UsageError(
      "--policy: expected spline, base-waveforms or fourier:K with K in [1, 64] (got '" + policy +
      "')");
}

/// Parses `none` (no value) or `moving-average[:GAMMA]` (gamma).
std::optional<double> parse_baseline(const std::string& baseline) {
  const std::string prefix = "moving-average";
  if (baseline == "none")
    return std::nullopt;
  if (baseline == prefix)
    return wpg::StrokeLearningParams{}.baseline_gamma;
  if (baseline.rfind(prefix + ":", 0) != 0) {
    throw UsageError("--baseline: expected none or moving-average[:GAMMA] (got '" + baseline +
                     "')");
  }
  try {
    std::size_t used = 0;
    const std::string value = baseline.substr(prefix.size() + 1);
    const double gamma = std::stod(value, &used);
    if (used != value.size() || !(gamma > 0.0 && gamma <= 1.0))
      throw std::invalid_argument(value);
    return gamma;
  } catch (const std::exception&) {
    throw UsageError("--baseline: GAMMA in moving-average:GAMMA must be in (0, 1] (got '" +
                     baseline + "')");
  }
}

/// The mean reward of the first and of the last kWindow ok trials, kept without storing the
/// others (a run may be long).
class RewardWindows {
 public:
  static constexpr std::size_t kWindow = 20;

  void add(double reward) {
    if (m_count < kWindow)
      m_first[m_count] = reward;
    m_last[m_count % kWindow] = reward;
    ++m_count;
  }
  std::size_t size() const { return std::min(m_count, kWindow); }
  double first_mean() const { return mean(m_first); }
  double last_mean() const { return mean(m_last); }

 private:
  double mean(const std::array<double, kWindow>& values) const {
    double sum = 0.0;
    for (std::size_t i = 0; i < size(); ++i)
      sum += values[i];
    return size() > 0 ? sum / double(size()) : std::nan("");
  }

  std::array<double, kWindow> m_first{};
  std::array<double, kWindow> m_last{};  // a ring: the last min(count, kWindow) rewards
  std::size_t m_count = 0;
};

/// The progress display: a bar with the reward and an ETA on a terminal, plain lines otherwise.
class Progress {
 public:
  Progress(std::uint64_t total, bool quiet)
      : m_total(total),
        m_quiet(quiet),
        m_tty(::isatty(STDERR_FILENO) == 1),
        m_start(std::chrono::steady_clock::now()) {}

  void update(const wpg::TrialResult& r, double smoothed_reward) {
    if (m_quiet)
      return;
    const double elapsed = seconds_since_start();
    const double eta =
        r.trial > m_first ? elapsed / double(r.trial - m_first) * double(m_total - r.trial) : 0.0;
    if (m_tty) {
      const int width = 30;
      const int filled = static_cast<int>(width * double(r.trial) / double(m_total));
      std::fprintf(stderr, "\r[%s%s] %llu/%llu  reward %.4g  ETA %.0f s ",
                   std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - filled), '.').c_str(),
                   static_cast<unsigned long long>(r.trial),
                   static_cast<unsigned long long>(m_total), smoothed_reward, eta);
      if (r.trial == m_total)
        std::fputc('\n', stderr);
    } else if (r.trial % std::max<std::uint64_t>(1, m_total / 10) == 0 || r.trial == m_total) {
      std::fprintf(
          stderr, "trial %llu/%llu reward %.4g (%s)\n", static_cast<unsigned long long>(r.trial),
          static_cast<unsigned long long>(m_total), smoothed_reward, wpg::to_string(r.status));
    }
  }
  void set_first(std::uint64_t first) { m_first = first; }
  double seconds_since_start() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
  }

 private:
  std::uint64_t m_total;
  std::uint64_t m_first = 0;
  bool m_quiet;
  bool m_tty;
  std::chrono::steady_clock::time_point m_start;
};

/// The noise-free optimum of the default stroke (A = 0.03 m, T = 1 s) on the default MockPlate
/// (docs/figures/mock_plate_optimum.csv), drawn with --truth at that stroke.
constexpr double kMockOptimum = 5.5843;

/// gnuplot script after `dir`, `log`, `done`, `middle`, `total`, `status` and `truth` (the log's
/// columns of status and true_reward) are set. wpg-learn sets `tmp`
/// to render into NAME.png.tmp and renames that over NAME.png (a viewer never sees a partial PNG).
constexpr const char* kPlotScript = R"(
if (!exists('tmp')) tmp = ''
set datafile separator ','
set terminal pngcairo size 900,500 noenhanced
set grid
set output dir.'/learning_curve.png'.tmp
set title sprintf('wpg-learn: reward (inverse cost of transport) per trial, %d of %d trials', done, total)
set xlabel 'trial'
set ylabel 'reward 1/c_mt (dimensionless)'
set xrange [0:total]
set key bottom right
plot log using 1:(strcol(status) eq 'ok' ? $2 : NaN) every ::1 with points pt 7 ps 0.4 lc rgb '#8888cc' title 'measured reward of each trial (w + z)', \
     '' using 1:(strcol(status) eq 'ok' ? $3 : NaN) every ::1 with lines lw 2 lc rgb '#cc3333' title 'baseline (moving average)')";

/// The learning curve's extra curves: the evaluation rows (--eval-every), the true reward of w
/// and the optimum (--truth; the columns of the CostOfTransport log).
constexpr const char* kPlotEvaluated = R"(, \
     '' using 1:(strcol(status) eq 'evaluation' ? $2 : NaN) every ::1 with linespoints pt 5 ps 0.6 lc rgb '#228822' title 'evaluated reward of w (--eval-every)')";
constexpr const char* kPlotTruth = R"(, \
     '' using 1:(strcol(status) ne 'evaluation' ? column(truth) : NaN) every ::1 with lines lw 2 lc rgb '#000000' title 'true reward of w (--truth)')";
constexpr const char* kPlotOptimum = R"(, \
     optimum with lines dt 2 lc rgb '#555555' title sprintf('optimum %.4g (noise-free)', optimum))";

/// The waveform plot, after the learning curve.
constexpr const char* kPlotWaveforms = R"(
set output dir.'/waveforms.png'.tmp
set title sprintf('Stroke z(t) after %d of %d trials', done, total)
set xlabel 't [s]'
set ylabel 'z [m]'
set xrange [*:*]
set key top right
plot dir.'/waveforms.csv' using (strcol(1) eq 'initial' ? $2 : NaN):3 every ::1 with lines lw 2 title 'initial (trial 0)', \
     '' using (strcol(1) eq 'middle' ? $2 : NaN):3 every ::1 with lines lw 2 title sprintf('after trial %d', middle), \
     '' using (strcol(1) eq 'final' ? $2 : NaN):3 every ::1 with lines lw 2 title sprintf('after trial %d', done)
)";

/// `text` as a gnuplot single-quoted string, inside which nothing is substituted or escaped
/// (unlike a double-quoted one, where backquotes run shell commands); a quote is written twice.
std::string gnuplot_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    out += c;
    if (c == '\'')
      out += '\'';
  }
  return out + "'";
}

/// Runs `gnuplot -e "tmp='.tmp'" SCRIPT` directly, without a shell; throws if it cannot start or
/// fails.
void run_gnuplot(const fs::path& script) {
  std::string program = "gnuplot";
  std::string option = "-e";
  std::string command = "tmp = '.tmp'";
  std::string argument = script.string();
  char* argv[] = {program.data(), option.data(), command.data(), argument.data(), nullptr};
  pid_t pid = 0;
  if (const int error = ::posix_spawnp(&pid, program.c_str(), nullptr, nullptr, argv, environ)) {
    throw std::runtime_error("cannot run gnuplot (" + std::string(std::strerror(error)) +
                             "); install Debian's gnuplot-nox, or drop --plot");
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      throw std::runtime_error("waiting for gnuplot: " + std::string(std::strerror(errno)));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("gnuplot failed on '" + argument + "'; see its message above");
  }
}

/// The files --plot DIR writes.
constexpr std::array<const char*, 4> kPlotFiles{"waveforms.csv", "plot.gp", "learning_curve.png",
                                                "waveforms.png"};

/// Writes DIR/waveforms.csv and DIR/plot.gp (atomically, wpg::detail::write_file_atomically()),
/// and renders DIR/learning_curve.png and DIR/waveforms.png by running gnuplot on plot.gp, each
/// into NAME.png.tmp first (a stale one removed, never followed) and then renamed over NAME.png,
/// so that a viewer sees the previous PNG or the new one, never a partial one.
template <class P>
void plot(const Options& o, const P& stroke, const typename P::Parameters& w0,
          std::uint64_t trials_done) {
  using Parameters = typename P::Parameters;
  fs::create_directories(o.plot_dir);
  const std::vector<wpg::TrialLog::Row> rows = wpg::TrialLog::read(o.log);
  const auto policy_after = [&](std::uint64_t trial) -> Parameters {
    return trial >= 1 && trial <= rows.size() ? Parameters(rows[trial - 1].w) : w0;
  };
  std::ostringstream csv;
  csv << "label,t,z\n";
  const std::uint64_t middle = std::max<std::uint64_t>(1, trials_done / 2);
  const std::pair<const char*, Parameters> curves[] = {
      {"initial", w0}, {"middle", policy_after(middle)}, {"final", policy_after(trials_done)}};
  for (const auto& [label, w] : curves) {
    const auto z = stroke.waveform(w);
    for (int i = 0; i <= 200; ++i) {
      const double t = z.period() * i / 200.0;
      csv << label << ',' << wpg::detail::to_text(t) << ',' << wpg::detail::to_text(z(t)) << '\n';
    }
  }
  wpg::detail::write_file_atomically(fs::path(o.plot_dir) / "waveforms.csv", "plot data", csv.str(),
                                     false);
  const fs::path script = fs::path(o.plot_dir) / "plot.gp";
  // trial, reward, baseline, w, z, [period_s, amplitude_m,] status, energy_j, distance_m, detail,
  // [true_reward]
  Eigen::Index status_column = 4 + 2 * w0.size();
  if constexpr (requires { P::kLearnsTiming; })
    status_column += 2;
  std::ostringstream gp;
  gp << "dir = " << gnuplot_quoted(fs::absolute(o.plot_dir).string()) << '\n'
     << "log = " << gnuplot_quoted(fs::absolute(o.log).string()) << '\n'
     << "done = " << trials_done << "\nmiddle = " << middle << "\ntotal = " << o.trials << '\n'
     << "status = " << status_column << "\ntruth = " << status_column + 4 << '\n'
     << "optimum = " << wpg::detail::to_text(kMockOptimum) << '\n'
     << kPlotScript << (o.eval_every > 0 ? kPlotEvaluated : "") << (o.truth ? kPlotTruth : "")
     << (o.truth && o.amplitude == 0.03 && o.period == 1.0 ? kPlotOptimum : "") << kPlotWaveforms;
  wpg::detail::write_file_atomically(script, "gnuplot script", gp.str(), false);
  const std::array<fs::path, 2> pngs{fs::path(o.plot_dir) / "learning_curve.png",
                                     fs::path(o.plot_dir) / "waveforms.png"};
  for (const fs::path& png : pngs)
    wpg::detail::remove_stale_temporary(wpg::detail::temporary_path(png), "plot");
  run_gnuplot(fs::absolute(script));  // absolute: a DIR starting with - is not an option
  for (const fs::path& png : pngs)    // atomic: the same directory
    wpg::detail::rename_written_temporary(wpg::detail::temporary_path(png), png, "plot");
}

/// The bounds of --radius auto, as fractions of |w|.
constexpr double kMinAutoRadius = 0.002;
constexpr double kMaxAutoRadius = 0.3;
/// The window of --normalize-reward with a fixed radius: the one it had before --radius auto's
/// went to 60 trials, so that its logs do not change.
constexpr double kNormalizeWindow = 40.0;

/// Any of wpg-learn's optimisers (shell or Gaussian sampling, with or without a baseline, the
/// SNR-tuned radius) as one type of the AskTellOptimizer concept, so that the Learner is compiled
/// once per rig and policy rather than once per combination: about 60 instantiations were 80 s
/// of CPU for this file alone. One virtual call per ask and tell; nothing allocates but a copy.
template <class Vector>
class AnyOptimizer {
 public:
  template <wpg::AskTellOptimizer O>
  AnyOptimizer(O optimizer)  // NOLINT(google-explicit-constructor): wraps any optimiser
      : m_model(std::make_unique<Model<O>>(std::move(optimizer))) {}
  AnyOptimizer(const AnyOptimizer& other) : m_model(other.m_model->clone()) {}
  AnyOptimizer& operator=(const AnyOptimizer& other) {
    m_model = other.m_model->clone();
    return *this;
  }
  AnyOptimizer(AnyOptimizer&&) noexcept = default;
  AnyOptimizer& operator=(AnyOptimizer&&) noexcept = default;
  ~AnyOptimizer() = default;

  const Vector& ask(wpg::Rng& rng) { return m_model->ask(rng); }
  bool try_tell(double value) { return m_model->try_tell(value); }
  void discard() { m_model->discard(); }
  double last_baseline() const { return m_model->last_baseline(); }
  const Vector& parameters() const { return m_model->parameters(); }
  void save(std::ostream& os) const { m_model->save(os); }
  void load(std::istream& is) { m_model->load(is); }

 private:
  struct Concept {
    virtual ~Concept() = default;
    virtual std::unique_ptr<Concept> clone() const = 0;
    virtual const Vector& ask(wpg::Rng& rng) = 0;
    virtual bool try_tell(double value) = 0;
    virtual void discard() = 0;
    virtual double last_baseline() const = 0;
    virtual const Vector& parameters() const = 0;
    virtual void save(std::ostream& os) const = 0;
    virtual void load(std::istream& is) = 0;
  };
  template <class O>
  struct Model final : Concept {
    static_assert(std::is_same_v<
                  std::remove_cvref_t<decltype(std::declval<const O&>().parameters())>, Vector>);
    explicit Model(O o) : optimizer(std::move(o)) {}
    std::unique_ptr<Concept> clone() const override { return std::make_unique<Model>(*this); }
    const Vector& ask(wpg::Rng& rng) override { return optimizer.ask(rng); }
    bool try_tell(double value) override { return optimizer.try_tell(value); }
    void discard() override { optimizer.discard(); }
    double last_baseline() const override { return optimizer.last_baseline(); }
    const Vector& parameters() const override { return optimizer.parameters(); }
    void save(std::ostream& os) const override { optimizer.save(os); }
    void load(std::istream& is) override { optimizer.load(is); }
    O optimizer;
  };
  std::unique_ptr<Concept> m_model;
};

template <class Rig, class P>
int learn(Rig& rig, const Options& o, const P& stroke, const typename P::Parameters& w0,
          AnyOptimizer<typename P::Parameters> optimizer) {
  wpg::Learner learner(rig, stroke, std::move(optimizer),
                       {.trials = o.trials,
                        .periods_per_trial = o.periods_per_trial,
                        .settling_periods = o.settling_periods,
                        .seed = wpg::learner_seed(o.seed),
                        .eval_every = o.eval_every,
                        .durable = o.durable || o.rig != "mock",
                        .config = o.fingerprint()});
  if (o.truth) {  // only with --rig mock (check())
    learner.set_truth([&stroke, plate = o.mock().noise_free()](const typename P::Parameters& w) {
      const auto waveform = stroke.waveform(w);
      const auto truth = wpg::steady_state_truth(plate, waveform, waveform.period());
      return truth ? truth->reward : std::nan("");
    });
  }
  for (const auto& file : {o.log, o.checkpoint})  // once the Learner has checked the settings
    fs::create_directories(fs::absolute(file).parent_path());
  learner.set_log(o.log, o.overwrite);
  learner.set_checkpoint(o.checkpoint);
  if (o.resume)
    learner.resume();

  Progress progress(o.trials, o.quiet);
  progress.set_first(learner.trials_done());
  double smoothed = std::nan("");
  RewardWindows rewards;
  bool plot_during_run = o.plot_every > 0;
  const auto summary = learner.run([&](const wpg::TrialResult& r) {
    if (r.status == wpg::TrialStatus::ok) {
      smoothed = std::isnan(smoothed) ? r.reward : 0.9 * smoothed + 0.1 * r.reward;
      rewards.add(r.reward);
    }
    progress.update(r, smoothed);
    // --plot-every: counted in trials of the whole run, so a resumed run keeps the cadence; the
    // last trial is plotted below. A failed plot stops these, not the learning.
    if (plot_during_run && r.trial % o.plot_every == 0 && r.trial < o.trials) {
      try {
        plot(o, stroke, w0 / w0.norm() * r.w.norm(), r.trial);
      } catch (const std::exception& e) {
        const bool bar = !o.quiet && ::isatty(STDERR_FILENO) == 1;  // end the bar's line
        std::fprintf(stderr, "%swpg-learn: --plot-every: %s; no more plots until the end\n",
                     bar ? "\n" : "", e.what());
        plot_during_run = false;
      }
    }
    return true;
  });

  const auto& w = learner.optimizer().parameters();
  std::string w_text;
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    char cell[32];
    std::snprintf(cell, sizeof cell, "%s%.4f", i > 0 ? ", " : "", w(i));
    w_text += cell;
  }
  std::fprintf(stderr,
               "wpg-learn: %llu trials done (%llu ok, %llu rejected, %llu invalid, %llu rig "
               "faults this run) in %.1f s\n"
               "  reward %.4g -> %.4g (mean of the first and last %zu ok trials of this run)\n"
               "  w = [%s]\n  log: %s  checkpoint: %s\n",
               static_cast<unsigned long long>(summary.trials),
               static_cast<unsigned long long>(summary.ok),
               static_cast<unsigned long long>(summary.rejected),
               static_cast<unsigned long long>(summary.invalid),
               static_cast<unsigned long long>(summary.faults), progress.seconds_since_start(),
               rewards.first_mean(), rewards.last_mean(), rewards.size(), w_text.c_str(),
               o.log.c_str(), o.checkpoint.c_str());
  if constexpr (requires { P::kLearnsTiming; }) {  // w ends with the coordinates of T and A
    const auto z = stroke.waveform(w);
    std::fprintf(stderr, "  learned: T = %.4f s, A = %.4f m\n", z.period(), z.amplitude());
  }
  if (!o.plot_dir.empty()) {
    plot(o, stroke, w0 / w0.norm() * w.norm(), summary.trials);
    std::fprintf(stderr, "  plots: %s/learning_curve.png %s/waveforms.png\n", o.plot_dir.c_str(),
                 o.plot_dir.c_str());
  }
  if (summary.reason == wpg::StopReason::rig_fault) {
    std::fprintf(stderr,
                 "wpg-learn: stopped by a rig fault (%s%s): %s\n  the log and checkpoint are "
                 "consistent; fix the rig and run again with --resume\n",
                 wpg::to_string(summary.fault->code),
                 summary.fault->recoverable ? ", recoverable, repeated" : ", not recoverable",
                 summary.fault->detail.c_str());
    return 3;
  }
  return 0;
}

/// Learns the shape of `stroke` from w0, and its period and amplitude too when --learn-period or
/// --learn-amplitude asks (wpg::TimedStroke, with |w0| as its scale and the rig's sample rate).
template <class Rig, class P>
int learn_stroke(Rig& rig, const Options& o, const P& stroke, const typename P::Parameters& w0) {
  const wpg::StrokeLearningParams settings{.radius_fraction = o.radius,
                                           .sigma_fraction = o.sigma,
                                           .learning_rate = o.learning_rate,
                                           .trace_decay = o.trace_decay};
  const auto with_sampler = [&](const auto& policy, const auto& w, auto update) {
    if (o.auto_radius || o.normalize_reward) {  // check(): shell, moving average
      constexpr int N = std::decay_t<decltype(w)>::RowsAtCompileTime;
      const double norm = wpg::detail::safe_norm(w);
      return learn(rig, o, policy, w,
                   wpg::SnrTunedWeightPerturbation<N>(
                       {w, settings.shell_sampler(w), update,
                        wpg::MovingAverageBaseline(*parse_baseline(o.baseline))},
                       {.tune_radius = o.auto_radius,
                        .normalize_reward = o.normalize_reward,
                        .window = o.auto_radius ? wpg::SnrTunedParams{}.window : kNormalizeWindow,
                        .min_radius = kMinAutoRadius * norm,
                        .max_radius = kMaxAutoRadius * norm,
                        .adapt_step = o.auto_radius}));
    }
    const auto with_baseline = [&](auto sampler) {
      using S = decltype(sampler);
      if (const auto gamma = parse_baseline(o.baseline)) {
        return learn(rig, o, policy, w,
                     wpg::WeightPerturbation<S, wpg::MovingAverageBaseline>(
                         w, sampler, update, wpg::MovingAverageBaseline(*gamma)));
      }
      return learn(rig, o, policy, w,
                   wpg::WeightPerturbation<S, wpg::NoBaseline>(w, sampler, update));
    };
    if (o.sampler == "shell")
      return with_baseline(settings.shell_sampler(w));
    return with_baseline(settings.gaussian_sampler(w));
  };
  const auto period = parse_bounds("--learn-period", o.learn_period);
  const auto amplitude = parse_bounds("--learn-amplitude", o.learn_amplitude);
  if (!period && !amplitude)
    return with_sampler(stroke, w0, settings.update(w0));
  // The shape keeps its direction's meaning without fixed_norm (which would also rescale T and
  // A); w is boxed instead, [0, |w0|] on T and A (docs/learning.md, "Learning the period and
  // the amplitude").
  const wpg::TimedStroke<P> timed(stroke, {.period_s = period,
                                           .amplitude_m = amplitude,
                                           .scale = wpg::detail::safe_norm(w0),
                                           .sample_rate_hz = rig.info().sample_rate_hz});
  const Eigen::VectorXd w = timed.parameters(w0, o.period, o.amplitude);
  auto update = settings.update(w);
  update.fixed_norm = 0.0;
  update.lower_bound = timed.lower_bound();
  update.upper_bound = timed.upper_bound();
  return with_sampler(timed, w, update);
}

template <class Rig>
int learn_on(Rig& rig, const Options& o) {
  const wpg::SymmetricStrokeParams shape{.amplitude_m = o.amplitude, .period_s = o.period};
  if (o.policy == "spline") {
    const wpg::SymmetricStroke stroke(shape);
    return learn_stroke(rig, o, stroke, parse_init(o.init, stroke));
  }
  if (o.policy == "base-waveforms") {
    const wpg::BaseWaveformStroke stroke(shape);
    return learn_stroke(rig, o, stroke, parse_init(o.init, stroke));
  }
  const wpg::FourierStroke<> stroke(shape, parse_harmonics(o.policy));
  return learn_stroke(rig, o, stroke, parse_init(o.init, stroke));
}

/// Refuses outputs that share a path or are not regular files, and existing plots that neither
/// --overwrite nor --resume allows replacing; before any file is touched.
void check_outputs(const Options& o) {
  using wpg::detail::temporary_path;
  std::vector<wpg::detail::OutputName> outputs{
      {"--log", o.log},
      {"the --log's temporary file", temporary_path(o.log)},
      {"--checkpoint", o.checkpoint},
      {"the --checkpoint's temporary file", temporary_path(o.checkpoint)}};
  if (!o.plot_dir.empty()) {
    for (const char* name : kPlotFiles) {
      const fs::path file = fs::path(o.plot_dir) / name;
      outputs.push_back({"--plot's " + std::string(name), file});
      outputs.push_back({"--plot's temporary " + std::string(name), temporary_path(file)});
      if (!o.overwrite && !o.resume && fs::exists(fs::symlink_status(file))) {
        throw UsageError("--plot: '" + file.string() +
                         "' exists; pass --overwrite to replace the plots, or choose another "
                         "--plot DIR");
      }
    }
  }
  try {
    wpg::detail::require_distinct(outputs);
    for (std::size_t i = 0; i < outputs.size(); i += 2)
      wpg::detail::require_regular_or_absent(outputs[i].path, outputs[i].what);
  } catch (const std::exception& e) {  // InvalidArgument, IoError, a filesystem error
    throw UsageError(e.what());
  }
}

/// Reads --radius (a positive fraction, or auto with --radius-init) into `o`.
void parse_radius(Options& o, bool init_given) {
  if (o.radius_text == "auto") {
    o.auto_radius = true;
    o.normalize_reward = true;
    o.radius = o.radius_init;
    if (!(o.radius >= kMinAutoRadius && o.radius <= kMaxAutoRadius)) {
      throw UsageError("--radius-init: must be in [" + wpg::detail::to_text(kMinAutoRadius) + ", " +
                       wpg::detail::to_text(kMaxAutoRadius) + "], the range --radius auto " +
                       "tunes in (got " + wpg::detail::to_text(o.radius) + ")");
    }
    return;
  }
  if (init_given)
    throw UsageError("--radius-init: only with --radius auto; a fixed radius is --radius F");
  const std::string& text = o.radius_text;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), o.radius);
  if (error != std::errc{} || end != text.data() + text.size() || !(o.radius > 0.0) ||
      !std::isfinite(o.radius)) {
    throw UsageError("--radius: expected auto or a finite fraction of |w| > 0 (got '" + text +
                     "')");
  }
}

/// Checks the flags that CLI11 cannot, before any file is touched; `sigma_given`: --sigma was,
/// `init_given`: --radius-init was, `rate_given`: --learning-rate was.
void check(Options& o, bool sigma_given, bool init_given, bool rate_given) {
  parse_radius(o, init_given);
  if (o.normalize_reward) {
    if (o.sampler != "shell" || !parse_baseline(o.baseline)) {
      throw UsageError(std::string(o.auto_radius ? "--radius auto" : "--normalize-reward") +
                       ": works with --sampler shell and a moving-average baseline; drop "
                       "--sampler gaussian or --baseline none");
    }
    if (!rate_given)
      o.learning_rate = wpg::StrokeLearningParams{}.normalized_learning_rate;
  }
  if (sigma_given && o.sampler != "gaussian") {
    throw UsageError(
        "--sigma: sets the Gaussian sampler's width, and the shell sampler has none; add "
        "--sampler gaussian, or set the shell's size with --radius");
  }
  (void)parse_baseline(o.baseline);
  if (const int k = parse_harmonics(o.policy); k > 0)
    (void)parse_init(o.init, wpg::FourierStroke<>({}, k));
  else if (o.policy == "base-waveforms")
    (void)parse_init(o.init, wpg::BaseWaveformStroke());
  else
    (void)parse_init(o.init, wpg::SymmetricStroke());
  for (const auto& [flag, text, low, high, unit] :
       {std::tuple{"--learn-period", o.learn_period, wpg::RigLimits{}.min_period_s,
                   wpg::RigLimits{}.max_period_s, "s"},
        std::tuple{"--learn-amplitude", o.learn_amplitude, 0.0, wpg::RigLimits{}.max_abs_z_m,
                   "m"}}) {
    const auto bounds = parse_bounds(flag, text);
    if (bounds && !(bounds->min >= low && bounds->max <= high)) {
      throw UsageError(std::string(flag) + ": " + text + " is beyond the rig's limits [" +
                       wpg::detail::to_text(low) + ", " + wpg::detail::to_text(high) + "] " + unit);
    }
  }
  if (const auto period = parse_bounds("--learn-period", o.learn_period);
      period && !(o.period >= period->min && o.period <= period->max)) {
    throw UsageError("--learn-period: the initial --period " + wpg::detail::to_text(o.period) +
                     " s must lie within " + o.learn_period);
  }
  if (const auto amplitude = parse_bounds("--learn-amplitude", o.learn_amplitude);
      amplitude && !(o.amplitude >= amplitude->min && o.amplitude <= amplitude->max)) {
    throw UsageError("--learn-amplitude: the initial --amplitude " +
                     wpg::detail::to_text(o.amplitude) + " m must lie within " + o.learn_amplitude);
  }
  if (!o.plot_dir.empty() && (o.plot_dir + o.log).find('\n') != std::string::npos) {
    throw UsageError(
        "--plot: gnuplot reads its script line by line, so neither --plot nor --log "
        "may contain a newline");
  }
  if (o.rig != "mock" && (o.truth || o.mock_noise_scale != 1.0)) {
    throw UsageError(std::string(o.truth ? "--truth" : "--mock-noise-scale") +
                     ": only with --rig mock; a real rig's true reward and noise are unknown");
  }
  try {
    o.mock().validate();
  } catch (const wpg::InvalidArgument& e) {
    throw UsageError(std::string("--mock-noise-scale: ") + e.what());
  }
  if (o.plot_every > 0 && o.plot_dir.empty())
    throw UsageError("--plot-every: needs --plot DIR, the directory to draw into");
  if (o.checkpoint.empty())
    o.checkpoint = o.log + ".ckpt";
  check_outputs(o);
  if (o.resume) {
    if (!fs::exists(o.checkpoint)) {
      throw UsageError("--resume: no checkpoint '" + o.checkpoint +
                       "'; run without --resume first");
    }
  } else if (!o.overwrite) {
    for (const auto& file : {o.log, o.checkpoint}) {
      if (fs::exists(file)) {
        throw UsageError("'" + file +
                         "' exists; pass --resume to continue that run, --overwrite to replace it, "
                         "or choose another --log/--checkpoint");
      }
    }
  }
  if (o.rig != "mock") {  // --rig tcp://HOST:PORT or serial:PATH[@BAUD]: a PlateDriver
    try {
      (void)wpg::parse_rig_address(o.rig);
    } catch (const wpg::InvalidArgument& e) {
      throw UsageError(
          std::string("--rig: expected mock, tcp://HOST:PORT or serial:PATH[@BAUD]; ") + e.what());
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  wpg_tool::App app{
      "wpg-learn: learn the heaving plate's stroke by weight perturbation (shell "
      "sampling, one-flap online trials by default)."};
  app.describe("wpg-learn",
               {"wpg-learn --log out/learn/log.csv --plot out/learn",
                "wpg-learn --log out/learn/log.csv --trials 800 --resume",
                "wpg-learn --sampler gaussian --periods-per-trial 3 --settling-periods 12 "
                "--log out/episodic/log.csv",
                "wpg-learn --rig tcp://127.0.0.1:5555 --log out/rig/log.csv"});
  Options o;
  app.add_option("--rig", o.rig,
                 "mock (the simulated plate), tcp://HOST:PORT or serial:PATH[@BAUD]")
      ->capture_default_str();
  app.add_option("--sampler", o.sampler, "perturbation distribution")
      ->check(wpg_tool::one_of({"shell", "gaussian"}))
      ->capture_default_str();
  app.add_option("--radius", o.radius_text,
                 "shell radius, as a fraction of |w|, or auto: tuned online towards the "
                 "SNR-optimal radius from the measured noise and curvature (turns "
                 "--normalize-reward on)")
      ->capture_default_str();
  const wpg_tool::Option* radius_init =
      app.add_option("--radius-init", o.radius_init,
                     "with --radius auto: the initial radius, as a fraction of |w|")
          ->check(wpg_tool::positive())
          ->capture_default_str();
  app.add_flag("--normalize-reward", o.normalize_reward,
               "divide the step by a running RMS of (J - b), so that scaling the reward changes "
               "nothing; --learning-rate then defaults to " +
                   wpg::detail::to_text(wpg::StrokeLearningParams{}.normalized_learning_rate));
  const wpg_tool::Option* sigma =
      app.add_option("--sigma", o.sigma,
                     "with --sampler gaussian: sigma per component, as a fraction of |w|; the "
                     "default gives the shell's RMS magnitude")
          ->check(wpg_tool::positive())
          ->default_str("radius/sqrt(5)");
  const wpg_tool::Option* learning_rate =
      app.add_option("--learning-rate", o.learning_rate, "eta in dw = eta (J - b) z")
          ->check(wpg_tool::positive())
          ->capture_default_str();
  app.add_option("--baseline", o.baseline,
                 "none or moving-average[:GAMMA] (GAMMA default " +
                     wpg::detail::to_text(wpg::StrokeLearningParams{}.baseline_gamma) + ")")
      ->capture_default_str();
  app.add_option("--trials", o.trials, "total number of trials, including those before a resume")
      ->check(wpg_tool::whole<std::uint64_t>(1))
      ->capture_default_str();
  app.add_option("--periods-per-trial", o.periods_per_trial, "periods recorded per trial, K")
      ->check(wpg_tool::whole(1))
      ->capture_default_str();
  app.add_option("--settling-periods", o.settling_periods, "periods played before each trial, S")
      ->check(wpg_tool::whole(0))
      ->capture_default_str();
  app.add_option("--amplitude", o.amplitude, "peak heave A [m]")
      ->check(wpg_tool::positive())
      ->capture_default_str();
  app.add_option("--period", o.period, "flap period T [s]")
      ->check(wpg_tool::positive())
      ->capture_default_str();
  app.add_option("--init", o.init, "initial stroke: square, sine, triangle or W1,W2,W3,W4,W5")
      ->capture_default_str();
  app.add_option("--seed", o.seed,
                 "seeds the simulated plate, as wpg-rig-sim --seed does, and the learner with a "
                 "stream of its own, wpg::learner_seed(N)")
      ->check(wpg_tool::whole<std::uint64_t>(0))
      ->capture_default_str();
  app.add_option("--log", o.log, "trial log (CSV)")->check(wpg_tool::path())->capture_default_str();
  app.add_option("--checkpoint", o.checkpoint, "checkpoint file")
      ->check(wpg_tool::path())
      ->default_str("<log>.ckpt");
  app.add_flag("--resume", o.resume, "continue the run saved in --checkpoint");
  app.add_flag("--overwrite", o.overwrite,
               "replace an existing log, checkpoint and plots (regular files only: never a "
               "directory, link or device)");
  app.add_flag("--durable", o.durable,
               "fsync the log and checkpoint before each next trial (always on with a real rig; "
               "off by default on mock, where a power loss costs only simulated trials)");
  app.add_option("--plot", o.plot_dir,
                 "write learning_curve.png and waveforms.png into DIR (default: no plots)")
      ->check(wpg_tool::path());
  app.add_option("--plot-every", o.plot_every,
                 "with --plot: also redraw the PNGs every N trials during the run (0: only at "
                 "the end)")
      ->check(wpg_tool::whole<std::uint64_t>(0))
      ->capture_default_str();
  app.add_option("--policy", o.policy,
                 "stroke parameterisation: spline (the paper's 13 knots), base-waveforms (a "
                 "smoothed square, a sine and a smoothed triangle) or fourier:K (K odd harmonics)")
      ->capture_default_str();
  app.add_option("--learn-period", o.learn_period,
                 "learn the period T too, within MIN:MAX [s] (default: T fixed at --period)");
  app.add_option("--learn-amplitude", o.learn_amplitude,
                 "learn the amplitude A too, within MIN:MAX [m] (default: A fixed at "
                 "--amplitude)");
  app.add_option("--trace-decay", o.trace_decay,
                 "gamma of the eligibility trace e <- gamma e + z, dw = eta (J - b) e (0: none)")
      ->check(wpg_tool::real("DECAY", "a number in [0, 1)",
                             [](double v) { return v >= 0.0 && v < 1.0; }))
      ->capture_default_str();
  app.add_flag("--quiet", o.quiet, "no progress display");
  app.add_option("--mock-noise-scale", o.mock_noise_scale,
                 "with --rig mock: multiply the plate's turbulence and load-cell noise by S (0: "
                 "noise-free; at most 5, where the turbulence intensity reaches 1)")
      ->check(wpg_tool::non_negative())
      ->capture_default_str();
  app.add_flag("--truth", o.truth,
               "with --rig mock: add the log column true_reward, the noise-free steady-state "
               "reward of the policy w after each row (unknowable on a real rig)");
  app.add_option("--eval-every", o.eval_every,
                 "every K learning trials, one trial of the unperturbed policy w, logged with "
                 "status evaluation and never learned from (0: none)")
      ->check(wpg_tool::whole<std::uint64_t>(0))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
    check(o, sigma->count() > 0, radius_init->count() > 0, learning_rate->count() > 0);
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "wpg-learn: %s\n", e.what());
    return 2;
  }
  try {
    if (o.rig == "mock") {
      wpg::MockPlate plate(o.mock());
      return learn_on(plate, o);
    }
    // A rig controller (or wpg-rig-sim) behind the rig protocol, docs/protocol.md.
    const wpg::PlateDriverParams params;
    wpg::Transport transport = [&] {
      try {
        return wpg::open_transport(o.rig, std::chrono::milliseconds(params.connect_timeout_ms));
      } catch (const wpg::IoError& e) {  // nothing there: say what to try
        const bool tcp = o.rig.rfind("tcp://", 0) == 0;
        throw std::runtime_error(
            std::string(e.what()) + "\n  hint: is the rig controller running" +
            (tcp ? " and listening there? Without one, `wpg-rig-sim --listen " + o.rig +
                       "` stands in for a rig."
                 : " and connected? Without one, `wpg-rig-sim --listen pty` stands in for a rig "
                   "and prints the serial:PATH to pass as --rig."));
      }
    }();
    wpg::PlateDriver driver(std::move(transport), params);  // a refused hello speaks for itself
    return learn_on(driver, o);
  } catch (const wpg::InvalidArgument& e) {
    std::fprintf(stderr, "wpg-learn: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wpg-learn: %s\n", e.what());
    return 1;
  }
}
