// The Python module wpg._wpg (docs/python.md): wpg's public API with numpy arrays in and out, one
// translation unit so that it stays cheap to compile. Three adapters are the binding's own:
// - AnyWeightPerturbation: WeightPerturbation over a dynamic dimension with the sampler and the
//   baseline chosen at run time (through HeldSampler and HeldBaseline, so that WeightPerturbation
//   is compiled twice, not for each of the 16 combinations), an AskTellOptimizer;
// - PythonRig: any Python object with info(), run(setpoints, request, record) and stop() as a
//   RigInterface;
// - monte_carlo with a Python cost that takes a whole batch of points as one (M, N) array.
// Loops in C++ that call no Python release the GIL.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/operators.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <wpg/driver.hpp>
#include <wpg/wpg.hpp>

namespace py = pybind11;
using namespace pybind11::literals;

namespace {

using Eigen::VectorXd;
using Gauss = wpg::GaussianSampler<>;
using Shell = wpg::ShellSampler<>;
using AntiGauss = wpg::Antithetic<Gauss>;
using AntiShell = wpg::Antithetic<Shell>;

/// wpg.Antithetic: antithetic pairs over a Gaussian or a shell sampler.
struct AntitheticSampler {
  std::variant<AntiGauss, AntiShell> sampler;
};

using AnySampler = std::variant<Gauss, Shell, AntiGauss, AntiShell>;
using AnyBaseline = std::variant<wpg::NoBaseline, wpg::ConstantBaseline, wpg::MovingAverageBaseline,
                                 wpg::EvaluatedBaseline>;

/// The first of the bound types T... that `object` is, or a TypeError naming `what`.
template <class Variant, class... T>
Variant one_of(const py::handle& object, const char* what) {
  std::optional<Variant> found;
  ((!found && py::isinstance<T>(object) ? (void)found.emplace(object.cast<T>()) : (void)0), ...);
  if (!found)
    throw py::type_error(std::string(what) + ", not " +
                         py::str(py::type::of(object)).cast<std::string>());
  return *found;
}

/// A Python argument "sampler": a GaussianSampler, a ShellSampler or an Antithetic.
AnySampler any_sampler(const py::handle& object) {
  if (py::isinstance<AntitheticSampler>(object))
    return std::visit([](const auto& a) -> AnySampler { return a; },
                      object.cast<const AntitheticSampler&>().sampler);
  return one_of<AnySampler, Gauss, Shell>(
      object, "sampler must be a GaussianSampler, a ShellSampler or an Antithetic");
}

/// A Python argument "baseline".
AnyBaseline any_baseline(const py::handle& object) {
  return one_of<AnyBaseline, wpg::NoBaseline, wpg::ConstantBaseline, wpg::MovingAverageBaseline,
                wpg::EvaluatedBaseline>(object,
                                        "baseline must be a NoBaseline, a ConstantBaseline, a "
                                        "MovingAverageBaseline or an EvaluatedBaseline");
}

/// A std::variant of samplers, of baselines or of optimisers as one model of their concept: every
/// call goes to the alternative held, so the draws, values and saved text are exactly that
/// alternative's.
/// WeightPerturbation is then compiled for one sampler type and two baseline types instead of
/// every combination.
template <class Variant>
struct Held {
  Variant held;

  template <class F>
  decltype(auto) visit(F&& f) {
    return std::visit(std::forward<F>(f), held);
  }
  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), held);
  }
  void save(std::ostream& os) const {
    visit([&](const auto& x) { x.save(os); });
  }
  void load(std::istream& is) {
    visit([&](auto& x) { x.load(is); });
  }
};

/// Any of AnySampler's samplers as a wpg::Sampler over a dynamic dimension.
struct HeldSampler : Held<AnySampler> {
  static constexpr int Dim = wpg::Dynamic;
  wpg::Index dim() const {
    return visit([](const auto& s) { return s.dim(); });
  }
  double component_variance() const {
    return visit([](const auto& s) { return s.component_variance(); });
  }
  void draw(wpg::Rng& rng, VectorXd& out) {
    visit([&](auto& s) { s.draw(rng, out); });
  }
};
static_assert(wpg::Sampler<HeldSampler>);

/// The baselines that do not evaluate the centre (all but EvaluatedBaseline) as one
/// wpg::Baseline.
struct HeldBaseline
    : Held<std::variant<wpg::NoBaseline, wpg::ConstantBaseline, wpg::MovingAverageBaseline>> {
  static constexpr bool evaluates_center = false;
  std::optional<double> value() const {
    return visit([](const auto& b) { return b.value(); });
  }
  void observe(double j) {
    visit([&](auto& b) { b.observe(j); });
  }
};
static_assert(wpg::Baseline<HeldBaseline>);

/// WeightPerturbation over a dynamic dimension whose sampler and baseline are chosen at run time:
/// an AskTellOptimizer the Learner takes, and wpg.WeightPerturbation in Python.
class AnyWeightPerturbation
    : Held<std::variant<wpg::WeightPerturbation<HeldSampler, HeldBaseline>,
                        wpg::WeightPerturbation<HeldSampler, wpg::EvaluatedBaseline>>> {
 public:
  using Params = wpg::WeightPerturbationParams<wpg::Dynamic>;

  AnyWeightPerturbation(const VectorXd& w0, const AnySampler& sampler, const Params& params,
                        const AnyBaseline& baseline)
      : Held{std::visit(
            [&](const auto& b) -> decltype(held) {
              using B = std::decay_t<decltype(b)>;
              if constexpr (B::evaluates_center)
                return wpg::WeightPerturbation<HeldSampler, B>(w0, HeldSampler{{sampler}}, params,
                                                               b);
              else
                return wpg::WeightPerturbation<HeldSampler, HeldBaseline>(
                    w0, HeldSampler{{sampler}}, params, HeldBaseline{{b}});
            },
            baseline)} {}

  using Held::load;
  using Held::save;
  using Held::visit;

  const VectorXd& ask(wpg::Rng& rng) {
    return visit([&](auto& o) -> const VectorXd& { return o.ask(rng); });
  }
  bool try_tell(double value) {
    return visit([&](auto& o) { return o.try_tell(value); });
  }
  void tell(double value) {
    visit([&](auto& o) { o.tell(value); });
  }
  void discard() {
    visit([](auto& o) { o.discard(); });
  }
  const VectorXd& parameters() const {
    return visit([](const auto& o) -> const VectorXd& { return o.parameters(); });
  }
  const VectorXd& perturbation() const {
    return visit([](const auto& o) -> const VectorXd& { return o.perturbation(); });
  }
  const VectorXd& last_step() const {
    return visit([](const auto& o) -> const VectorXd& { return o.last_step(); });
  }
  double last_baseline() const {
    return visit([](const auto& o) { return o.last_baseline(); });
  }
  std::string pending() const {
    return visit([](const auto& o) {
      using P = typename std::decay_t<decltype(o)>::Pending;
      switch (o.pending()) {
        case P::none:
          return "none";
        case P::center:
          return "center";
        case P::perturbed:
          return "perturbed";
      }
      return "none";
    });
  }
  std::uint64_t trials() const {
    return visit([](const auto& o) { return o.trials(); });
  }
  std::uint64_t updates() const {
    return visit([](const auto& o) { return o.updates(); });
  }
};

static_assert(wpg::AskTellOptimizer<AnyWeightPerturbation>);

/// The stroke optimisers of StrokeLearningParams, over a dynamic dimension.
template <class S5, class B>
AnyWeightPerturbation stroke_optimizer(const wpg::StrokeLearningParams& settings,
                                       const wpg::SymmetricStroke::Parameters& w0,
                                       const S5& sampler, const B& baseline) {
  const auto update = settings.update(w0);
  AnyWeightPerturbation::Params params{.learning_rate = update.learning_rate,
                                       .goal = update.goal,
                                       .max_step_norm = update.max_step_norm,
                                       .fixed_norm = update.fixed_norm};
  if constexpr (std::is_same_v<S5, wpg::ShellSampler<5>>)
    return {w0, Shell(5, sampler.radius()), params, baseline};
  else
    return {w0, Gauss(5, sampler.sigma()), params, baseline};
}

/// Text of a save(std::ostream&) method.
template <class T>
std::string saved(const T& object) {
  std::ostringstream os;
  object.save(os);
  return os.str();
}

template <class T>
void load_text(T& object, const std::string& text) {
  std::istringstream is(text);
  object.load(is);
}

/// Makes a numpy view of a C++ buffer read-only, so Python cannot write into the buffer.
void make_read_only(const py::array& view) {
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
}

/// The C++ values a Python rig's run() or stop() may return: None (success), a RigStatus or a
/// RigFault.
wpg::RigStatus rig_status(const py::object& result, const char* method) {
  if (result.is_none())
    return {};
  if (py::isinstance<wpg::RigStatus>(result))
    return result.cast<wpg::RigStatus>();
  if (py::isinstance<wpg::RigFault>(result))
    return result.cast<wpg::RigFault>();
  throw py::type_error(std::string("Python rig: ") + method +
                       "() must return None, a wpg.RigStatus or a wpg.RigFault, not " +
                       py::str(py::type::of(result)).cast<std::string>());
}

/// wpg.TrajectoryRejected, so that a Python rig's refusal reaches the Learner as the C++ type.
py::handle g_trajectory_rejected;

/// A Python object with info(), run(setpoints, request, record) and stop() as a RigInterface.
/// info() is read once, at construction. run() gets the setpoints as a read-only numpy view and
/// the Learner's own StrokeRecord to fill; it returns None, a RigStatus or a RigFault (a fault is
/// a value, as in C++). A wpg.TrajectoryRejected it raises is a rejected trial; any other
/// exception stops the rig and propagates out of Learner.run().
class PythonRig {
 public:
  explicit PythonRig(py::object rig) : m_rig(std::move(rig)) {
    for (const char* method : {"info", "run", "stop"}) {
      if (!py::hasattr(m_rig, method))
        throw wpg::InvalidArgument(std::string("Learner: the rig has no ") + method +
                                   "() method; a Python rig needs info(), run(setpoints, "
                                   "request, record) and stop()");
    }
    const py::object info = m_rig.attr("info")();
    if (!py::isinstance<wpg::RigInfo>(info))
      throw wpg::InvalidArgument("Learner: the rig's info() must return a wpg.RigInfo");
    m_info = info.cast<wpg::RigInfo>();
    m_info.validate();
  }

  const wpg::RigInfo& info() const noexcept { return m_info; }

  wpg::RigStatus run(std::span<const double> setpoints, const wpg::RunRequest& request,
                     wpg::StrokeRecord& record) {
    const py::gil_scoped_acquire gil;
    py::array_t<double> view(static_cast<py::ssize_t>(setpoints.size()), setpoints.data(),
                             py::none());
    make_read_only(view);
    try {
      return rig_status(
          m_rig.attr("run")(view, request, py::cast(&record, py::return_value_policy::reference)),
          "run");
    } catch (py::error_already_set& e) {
      if (e.matches(g_trajectory_rejected))
        throw wpg::TrajectoryRejected(py::str(e.value()).cast<std::string>());
      throw;
    }
  }

  wpg::RigStatus stop() {
    const py::gil_scoped_acquire gil;
    return rig_status(m_rig.attr("stop")(), "stop");
  }

 private:
  py::object m_rig;
  wpg::RigInfo m_info;
};

static_assert(wpg::RigInterface<PythonRig>);

template <class Rig>
using StrokeLearner =
    wpg::Learner<Rig, wpg::SymmetricStroke, wpg::CostOfTransport, AnyWeightPerturbation>;

/// wpg.Learner: the stroke learner over a MockPlate, a PlateDriver or a Python rig.
class AnyLearner {
 public:
  AnyLearner(py::object rig, const wpg::SymmetricStroke& policy,
             const AnyWeightPerturbation& optimizer, const wpg::LearnerParams& params,
             const std::optional<wpg::CostOfTransport>& reward)
      : m_rig_object(rig) {
    const auto make = [&](auto& r) {
      using Rig = std::decay_t<decltype(r)>;
      m_learner = reward
                      ? std::make_unique<StrokeLearner<Rig>>(r, policy, optimizer, params, *reward)
                      : std::make_unique<StrokeLearner<Rig>>(r, policy, optimizer, params);
    };
    if (py::isinstance<wpg::MockPlate>(rig)) {
      make(rig.cast<wpg::MockPlate&>());
    } else if (py::isinstance<wpg::PlateDriver>(rig)) {
      make(rig.cast<wpg::PlateDriver&>());
    } else {
      m_python_rig = std::make_unique<PythonRig>(std::move(rig));
      make(*m_python_rig);
    }
  }

  template <class F>
  decltype(auto) visit(F&& f) {
    return std::visit([&](auto& l) -> decltype(auto) { return f(*l); }, m_learner);
  }
  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit([&](const auto& l) -> decltype(auto) { return f(*l); }, m_learner);
  }

  wpg::RunSummary run(const std::optional<py::function>& callback) {
    wpg::TrialCallback call;
    if (callback) {
      call = [f = *callback](const wpg::TrialResult& r) {
        const py::gil_scoped_acquire gil;
        const py::object more = f(r);
        return more.is_none() || more.cast<bool>();
      };
    }
    const py::gil_scoped_release nogil;
    return visit([&](auto& l) { return l.run(call); });
  }

 private:
  py::object m_rig_object;  // keeps a MockPlate or PlateDriver alive
  std::unique_ptr<PythonRig> m_python_rig;
  std::variant<std::unique_ptr<StrokeLearner<wpg::MockPlate>>,
               std::unique_ptr<StrokeLearner<wpg::PlateDriver>>,
               std::unique_ptr<StrokeLearner<PythonRig>>>
      m_learner;
};

/// f(t) over a numpy array of times, in the array's shape, without the GIL.
template <class F>
py::array_t<double> map_times(
    const F& f, const py::array_t<double, py::array::c_style | py::array::forcecast>& t) {
  py::array_t<double> out(std::vector<py::ssize_t>(t.shape(), t.shape() + t.ndim()));
  const double* in = t.data();
  double* o = out.mutable_data();
  const auto n = static_cast<std::size_t>(t.size());
  const py::gil_scoped_release nogil;
  for (std::size_t i = 0; i < n; ++i)
    o[i] = f(in[i]);
  return out;
}

/// Binds obj(t), obj.<name>(t) for a scalar t and for an array of times.
template <class C, class F>
void def_of_time(C& cls, const char* name, F f, const char* doc) {
  using T = typename C::type;
  cls.def(
      name, [f](const T& self, double t) { return f(self, t); }, "t"_a, doc);
  cls.def(
      name,
      [f](const T& self, const py::array_t<double, py::array::c_style | py::array::forcecast>& t) {
        return map_times([&](double x) { return f(self, x); }, t);
      },
      "t"_a, doc);
}

/// A constructor from keyword arguments: each sets the attribute of that name.
template <class T>
auto kwargs_init() {
  return py::init([](const py::kwargs& kwargs) {
    py::object object = py::cast(T{});
    for (const auto& [key, value] : kwargs)
      py::setattr(object, key, value);
    return object.cast<T>();
  });
}

/// J(w) = value + g.(w - center) + (h/2) |w - center|^2: the isotropic quadratic of the closed
/// forms (snr::QuadraticModel at w0 = center), as a C++ cost for monte_carlo.
struct QuadraticCost {
  VectorXd center;
  VectorXd gradient;
  double curvature = 0.0;
  double value = 0.0;

  double operator()(const VectorXd& w) const {
    const double d2 = (w - center).squaredNorm();
    return value + gradient.dot(w - center) + 0.5 * curvature * d2;
  }
};

template <class S>
wpg::snr::MonteCarloResult monte_carlo_cpp(const S& sampler, const auto& cost, const VectorXd& w0,
                                           const wpg::snr::MonteCarloParams<>& params) {
  const py::gil_scoped_release nogil;
  return wpg::snr::monte_carlo(sampler, cost, w0, params);
}

/// A Python cost of a whole block of points as snr::monte_carlo's BlockCost: every call hands
/// the callable the block as one read-only (M, N) numpy view of the estimator's own buffer (no
/// copy; valid during the call only) and copies its M values back. The GIL is taken only around
/// the call. Holds the callable by pointer, so the estimator's copies touch no reference count.
struct PythonBlockCost {
  static constexpr wpg::Index kBlock = 4096;  // samples per call (MonteCarloParams::block)
  const py::function* cost;

  void operator()(const Eigen::Ref<const wpg::snr::PointBlock<wpg::Dynamic>>& points,
                  Eigen::Ref<VectorXd> values) const {
    const py::gil_scoped_acquire gil;
    const auto rows = static_cast<py::ssize_t>(points.cols());
    const auto dim = static_cast<py::ssize_t>(points.rows());
    constexpr auto kItem = static_cast<py::ssize_t>(sizeof(double));
    py::array_t<double> view({rows, dim}, {points.outerStride() * kItem, kItem}, points.data(),
                             py::none());
    make_read_only(view);
    const auto out =
        py::array_t<double, py::array::c_style | py::array::forcecast>::ensure((*cost)(view));
    if (!out || out.ndim() != 1 || out.shape(0) != rows)
      throw wpg::InvalidArgument("snr.monte_carlo: cost must return one value per row of its (" +
                                 std::to_string(rows) + ", " + std::to_string(dim) +
                                 ") argument, an array of shape (" + std::to_string(rows) + ",)");
    std::copy(out.data(), out.data() + rows, values.data());
  }
};

/// monte_carlo with a Python cost of a whole batch: the library's estimator in one pass, on one
/// thread, drawing PythonBlockCost::kBlock samples at a time and handing their points to the
/// cost as one array. The result is the one monte_carlo gives with the same cost in C++.
template <class S>
wpg::snr::MonteCarloResult monte_carlo_batched(const S& sampler, const py::function& cost,
                                               const VectorXd& w0,
                                               wpg::snr::MonteCarloParams<> params) {
  params.threads = 1;
  params.block = PythonBlockCost::kBlock;
  const py::gil_scoped_release nogil;
  return wpg::snr::monte_carlo(sampler, PythonBlockCost{&cost}, w0, params);
}

/// snr::Kernel from its name; InvalidArgument for another name.
wpg::snr::Kernel kernel_of(const std::string& name) {
  if (const auto k = wpg::snr::kernel_named(name))
    return *k;
  throw wpg::InvalidArgument(
      "snr.monte_carlo: kernel must be \"automatic\", \"portable\" or "
      "\"avx512\" (got \"" +
      name + "\")");
}

/// A new numpy array holding `v`.
py::array_t<double> array_of(const VectorXd& v) {
  return py::array_t<double>(v.size(), v.data());
}

py::array_t<double> draw(auto& sampler, wpg::Rng& rng) {
  VectorXd z(sampler.dim());
  sampler.draw(rng, z);
  return array_of(z);
}

wpg::Rng rng_from_state(const std::string& state) {
  wpg::Rng rng;
  std::istringstream is(state);
  if (!(is >> rng) || !(is >> std::ws).eof())
    throw wpg::FormatError("Rng.state: '" + state +
                           "' is not four decimal integers in [0, 2^64), not all zero");
  return rng;
}

using Setpoints = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::span<const double> span_of(const Setpoints& a) {
  return {a.data(), static_cast<std::size_t>(a.size())};
}

/// The run method of the C++ rigs: the setpoints as a numpy array (not copied when it is a
/// contiguous float64 array), the GIL released while the rig runs.
template <class Rig>
wpg::RigStatus run_rig(Rig& rig, const Setpoints& setpoints, const wpg::RunRequest& request,
                       wpg::StrokeRecord& record) {
  const py::gil_scoped_release nogil;
  return rig.run(span_of(setpoints), request, record);
}

void bind_core(py::module_& m) {
  auto invalid =
      py::register_exception<wpg::InvalidArgument>(m, "InvalidArgument", PyExc_ValueError);
  invalid.doc() =
      "A parameter or argument is invalid (a ValueError); the message names the "
      "component, the field and the value.";
  auto rejected =
      py::register_exception<wpg::TrajectoryRejected>(m, "TrajectoryRejected", invalid.ptr());
  rejected.doc() =
      "A trajectory a rig refuses before anything moves (an InvalidArgument). A "
      "Python rig raises it to have the Learner log the trial as rejected.";
  g_trajectory_rejected = rejected;
  py::register_exception<wpg::FormatError>(m, "FormatError", PyExc_RuntimeError).doc() =
      "Text that wpg reads back (a checkpoint, a saved state) is corrupt or belongs to "
      "something else.";
  py::register_exception<wpg::IoError>(m, "IoError", PyExc_OSError).doc() =
      "A file could not be created, read or written (an OSError); the message names the file.";
  py::register_exception<wpg::LogicError>(m, "LogicError", PyExc_RuntimeError).doc() =
      "A call came in the wrong order, e.g. tell() without a pending ask().";

  py::class_<wpg::Rng>(m, "Rng",
                       "xoshiro256++, the generator every draw takes. Its state is exact text "
                       "(four integers): `state` reads and sets it, so a run resumes bit for bit.")
      .def(py::init<std::uint64_t>(), "seed"_a = 0x5eed, "Seeded with SplitMix64.")
      .def(
          "__call__", [](wpg::Rng& r) { return r(); }, "The next 64-bit word.")
      .def("jump", &wpg::Rng::jump, "Advances by 2^128 draws: an independent stream.")
      .def(
          "uniform", [](wpg::Rng& r) { return wpg::detail::uniform01(r); },
          "A uniform double in [0, 1) with 53 random bits.")
      .def(
          "standard_normal", [](wpg::Rng& r) { return wpg::detail::standard_normal(r); },
          "One standard normal variate (exact ziggurat).")
      .def_property(
          "state",
          [](const wpg::Rng& r) {
            std::ostringstream os;
            os << r;
            return os.str();
          },
          [](wpg::Rng& r, const std::string& s) { r = rng_from_state(s); },
          "The state as four decimal integers; setting it raises FormatError for bad text.")
      .def_static("from_state", &rng_from_state, "state"_a, "A generator in the given state.")
      .def("__eq__", [](const wpg::Rng& a, const wpg::Rng& b) { return a == b; })
      .def("__copy__", [](const wpg::Rng& r) { return r; })
      .def(
          "__deepcopy__", [](const wpg::Rng& r, const py::dict&) { return r; }, "memo"_a)
      .def("__repr__", [](const wpg::Rng& r) {
        std::ostringstream os;
        os << "wpg.Rng.from_state('" << r << "')";
        return os.str();
      });
  m.def("stream_seed", &wpg::stream_seed, "seed"_a, "stream"_a,
        "The seed of stream `stream` of one user seed (SplitMix64 of seed + (stream + 1) * an "
        "odd constant).");
  m.def("learner_seed", &wpg::learner_seed, "seed"_a,
        "The Learner's seed when one user seed seeds both a MockPlate and the Learner, as "
        "wpg-learn --seed does: stream_seed(seed, 1).");
}

void bind_sampling(py::module_& m) {
  py::class_<Gauss>(m, "GaussianSampler", "z ~ N(0, sigma^2 I) in `dim` dimensions.")
      .def(py::init<wpg::Index, double>(), "dim"_a, "sigma"_a)
      .def_property_readonly("dim", &Gauss::dim)
      .def_property_readonly("sigma", &Gauss::sigma)
      .def("component_variance", &Gauss::component_variance, "E[z_i^2] = sigma^2.")
      .def("rms_magnitude", &Gauss::rms_magnitude, "sigma sqrt(dim).")
      .def(
          "draw", [](const Gauss& s, wpg::Rng& rng) { return draw(s, rng); }, "rng"_a,
          "One draw as a numpy array.")
      .def(
          "__call__", [](const Gauss& s, wpg::Rng& rng) { return draw(s, rng); }, "rng"_a);
  py::class_<Shell>(m, "ShellSampler", "z = r u, u uniform on the unit sphere (paper sec. 4.2).")
      .def(py::init<wpg::Index, double>(), "dim"_a, "radius"_a)
      .def_property_readonly("dim", &Shell::dim)
      .def_property_readonly("radius", &Shell::radius)
      .def("component_variance", &Shell::component_variance, "E[z_i^2] = r^2 / dim.")
      .def("rms_magnitude", &Shell::rms_magnitude, "r.")
      .def(
          "draw", [](const Shell& s, wpg::Rng& rng) { return draw(s, rng); }, "rng"_a,
          "One draw as a numpy array.")
      .def(
          "__call__", [](const Shell& s, wpg::Rng& rng) { return draw(s, rng); }, "rng"_a);
  py::class_<AntitheticSampler>(m, "Antithetic",
                                "z from an inner GaussianSampler or ShellSampler, then -z.")
      .def(py::init([](const py::object& inner) {
             return std::visit(
                 [](const auto& s) { return AntitheticSampler{wpg::Antithetic(s)}; },
                 one_of<std::variant<Gauss, Shell>, Gauss, Shell>(
                     inner, "Antithetic: inner must be a GaussianSampler or a ShellSampler"));
           }),
           "inner"_a)
      .def_property_readonly("dim",
                             [](const AntitheticSampler& a) {
                               return std::visit([](const auto& s) { return s.dim(); }, a.sampler);
                             })
      .def("component_variance",
           [](const AntitheticSampler& a) {
             return std::visit([](const auto& s) { return s.component_variance(); }, a.sampler);
           })
      .def_property_readonly("mirror_pending",
                             [](const AntitheticSampler& a) {
                               return std::visit([](const auto& s) { return s.mirror_pending(); },
                                                 a.sampler);
                             })
      .def(
          "draw",
          [](AntitheticSampler& a, wpg::Rng& rng) {
            return std::visit([&](auto& s) { return draw(s, rng); }, a.sampler);
          },
          "rng"_a)
      .def(
          "__call__",
          [](AntitheticSampler& a, wpg::Rng& rng) {
            return std::visit([&](auto& s) { return draw(s, rng); }, a.sampler);
          },
          "rng"_a);

  py::class_<wpg::NoBaseline>(m, "NoBaseline", "b = 0.")
      .def(py::init<>())
      .def("value", &wpg::NoBaseline::value);
  py::class_<wpg::ConstantBaseline>(m, "ConstantBaseline", "A fixed b.")
      .def(py::init<double>(), "b"_a = 0.0)
      .def("value", &wpg::ConstantBaseline::value);
  py::class_<wpg::MovingAverageBaseline>(m, "MovingAverageBaseline",
                                         "b <- gamma J + (1 - gamma) b; the first J sets b.")
      .def(py::init<double>(), "gamma"_a = 0.2)
      .def_property_readonly("gamma", &wpg::MovingAverageBaseline::gamma)
      .def("value", &wpg::MovingAverageBaseline::value)
      .def("observe", &wpg::MovingAverageBaseline::observe, "j"_a);
  py::class_<wpg::EvaluatedBaseline>(m, "EvaluatedBaseline",
                                     "b = J(w), measured before every perturbed trial.")
      .def(py::init<>())
      .def("value", &wpg::EvaluatedBaseline::value);

  py::enum_<wpg::Goal>(m, "Goal")
      .value("minimize", wpg::Goal::minimize)
      .value("maximize", wpg::Goal::maximize);

  py::class_<AnyWeightPerturbation>(
      m, "WeightPerturbation",
      "Weight perturbation (paper eq. (2)) as ask/tell: `w = wp.ask(rng)`, then "
      "`wp.tell(J)`. ask() is idempotent until tell(); save()/load() round-trip the whole "
      "state as exact text.")
      .def(
          py::init([](const VectorXd& w0, const py::object& sampler, const py::object& baseline,
                      double learning_rate, wpg::Goal goal, double max_step_norm, double fixed_norm,
                      std::optional<VectorXd> lower_bound, std::optional<VectorXd> upper_bound) {
            return AnyWeightPerturbation(w0, any_sampler(sampler),
                                         {.learning_rate = learning_rate,
                                          .goal = goal,
                                          .max_step_norm = max_step_norm,
                                          .fixed_norm = fixed_norm,
                                          .lower_bound = std::move(lower_bound),
                                          .upper_bound = std::move(upper_bound)},
                                         any_baseline(baseline));
          }),
          "w0"_a, "sampler"_a, "baseline"_a = wpg::MovingAverageBaseline(), py::kw_only(),
          "learning_rate"_a = 0.1, "goal"_a = wpg::Goal::minimize,
          "max_step_norm"_a = std::numeric_limits<double>::infinity(), "fixed_norm"_a = 0.0,
          "lower_bound"_a = py::none(), "upper_bound"_a = py::none())
      .def(
          "ask", [](AnyWeightPerturbation& o, wpg::Rng& rng) { return array_of(o.ask(rng)); },
          "rng"_a,
          "The candidate to evaluate next (a new array): w + z, or w for an evaluated "
          "baseline's centre.")
      .def("tell", &AnyWeightPerturbation::tell, "value"_a,
           "Applies the measured value; InvalidArgument for a value that is not finite.")
      .def("try_tell", &AnyWeightPerturbation::try_tell, "value"_a,
           "tell() as an outcome: False, nothing changed, for an unusable value.")
      .def("discard", &AnyWeightPerturbation::discard, "Drops the pending candidate.")
      .def_property_readonly(
          "parameters", [](const AnyWeightPerturbation& o) { return array_of(o.parameters()); })
      .def_property_readonly(
          "perturbation", [](const AnyWeightPerturbation& o) { return array_of(o.perturbation()); })
      .def_property_readonly("last_step",
                             [](const AnyWeightPerturbation& o) { return array_of(o.last_step()); })
      .def_property_readonly("last_baseline", &AnyWeightPerturbation::last_baseline)
      .def_property_readonly("pending", &AnyWeightPerturbation::pending,
                             "'none', 'center' or 'perturbed'.")
      .def_property_readonly("trials", &AnyWeightPerturbation::trials)
      .def_property_readonly("updates", &AnyWeightPerturbation::updates)
      .def("save", &saved<AnyWeightPerturbation>, "The whole state as exact text.")
      .def("load", &load_text<AnyWeightPerturbation>, "text"_a,
           "Restores a state from save() of an optimiser built alike; FormatError otherwise.")
      .def("__copy__", [](const AnyWeightPerturbation& o) { return o; })
      .def(
          "__deepcopy__", [](const AnyWeightPerturbation& o, const py::dict&) { return o; },
          "memo"_a);

  py::class_<wpg::StrokeLearningParams>(
      m, "StrokeLearningParams",
      "The paper's learning configuration for the stroke (wpg-learn's defaults).")
      .def(kwargs_init<wpg::StrokeLearningParams>())
      .def_readwrite("radius_fraction", &wpg::StrokeLearningParams::radius_fraction)
      .def_readwrite("sigma_fraction", &wpg::StrokeLearningParams::sigma_fraction)
      .def_readwrite("learning_rate", &wpg::StrokeLearningParams::learning_rate)
      .def_readwrite("baseline_gamma", &wpg::StrokeLearningParams::baseline_gamma)
      .def(
          "shell_optimizer",
          [](const wpg::StrokeLearningParams& s, const wpg::SymmetricStroke::Parameters& w0) {
            return stroke_optimizer(s, w0, s.shell_sampler(w0),
                                    wpg::MovingAverageBaseline(s.baseline_gamma));
          },
          "w0"_a, "Shell WP with a moving-average baseline from w0 (the paper's final set-up).")
      .def(
          "gaussian_optimizer",
          [](const wpg::StrokeLearningParams& s, const wpg::SymmetricStroke::Parameters& w0) {
            return stroke_optimizer(s, w0, s.gaussian_sampler(w0),
                                    wpg::MovingAverageBaseline(s.baseline_gamma));
          },
          "w0"_a, "The same with Gaussian sampling.");
}

void bind_policy(py::module_& m) {
  using Spline = wpg::PeriodicCubicSpline<>;
  py::class_<Spline> spline(m, "PeriodicCubicSpline",
                            "The periodic cubic spline through values at t = k period / K.");
  spline.def(py::init<double, const VectorXd&>(), "period"_a, "values"_a)
      .def_property_readonly("period", &Spline::period)
      .def_property_readonly("knots", &Spline::knots)
      .def_property_readonly("knot_spacing", &Spline::knot_spacing)
      .def_property_readonly(
          "coefficients", [](const Spline& s) { return s.coefficients(); },
          "K x 4: a + b s + c s^2 + d s^3 on each piece.")
      .def("max_abs", &Spline::max_abs, "Exact peak |z|.")
      .def("max_abs_derivative", &Spline::max_abs_derivative, "Exact peak |z'|.")
      .def("max_abs_second_derivative", &Spline::max_abs_second_derivative, "Exact peak |z''|.");
  def_of_time(
      spline, "__call__", [](const Spline& s, double t) { return s(t); }, "z(t).");
  def_of_time(
      spline, "derivative", [](const Spline& s, double t) { return s.derivative(t); }, "z'(t).");
  def_of_time(
      spline, "second_derivative", [](const Spline& s, double t) { return s.second_derivative(t); },
      "z''(t).");

  using W = wpg::StrokeWaveform;
  py::class_<W> waveform(m, "StrokeWaveform",
                         "One period of heave z(t) [m] with exact peaks; call it on a float or a "
                         "numpy array of times.");
  waveform.def("period", &W::period)
      .def("amplitude", &W::amplitude, "Exact peak |z| [m].")
      .def("peak_velocity", &W::peak_velocity, "Exact peak |z'| [m/s].")
      .def("peak_acceleration", &W::peak_acceleration, "Exact peak |z''| [m/s^2].");
  def_of_time(
      waveform, "__call__", [](const W& w, double t) { return w(t); }, "z(t) [m].");
  def_of_time(
      waveform, "velocity", [](const W& w, double t) { return w.velocity(t); }, "z'(t) [m/s].");
  def_of_time(
      waveform, "acceleration", [](const W& w, double t) { return w.acceleration(t); },
      "z''(t) [m/s^2].");

  py::class_<wpg::SymmetricStroke>(
      m, "SymmetricStroke",
      "The paper's 5-parameter stroke: knots (0, w1..w5, 0, -w1..-w5) at t = kT/12, scaled to "
      "an exact peak |z| of amplitude_m.")
      .def(py::init([](double amplitude_m, double period_s) {
             return wpg::SymmetricStroke({.amplitude_m = amplitude_m, .period_s = period_s});
           }),
           "amplitude_m"_a = 0.03, "period_s"_a = 1.0)
      .def_property_readonly("amplitude_m",
                             [](const wpg::SymmetricStroke& s) { return s.params().amplitude_m; })
      .def_property_readonly("period_s",
                             [](const wpg::SymmetricStroke& s) { return s.params().period_s; })
      .def_property_readonly_static(
          "dimension", [](const py::object&) { return wpg::SymmetricStroke::kParameters; })
      .def("waveform", &wpg::SymmetricStroke::waveform, "w"_a)
      .def_static("knot_values", &wpg::SymmetricStroke::knot_values, "w"_a)
      .def_static("square", &wpg::SymmetricStroke::square)
      .def_static("sine", &wpg::SymmetricStroke::sine)
      .def_static("triangle", &wpg::SymmetricStroke::triangle);

  py::class_<wpg::SafetyEnvelopeParams>(m, "SafetyEnvelopeParams")
      .def(kwargs_init<wpg::SafetyEnvelopeParams>())
      .def_readwrite("max_abs_z_m", &wpg::SafetyEnvelopeParams::max_abs_z_m)
      .def_readwrite("max_abs_velocity_m_s", &wpg::SafetyEnvelopeParams::max_abs_velocity_m_s)
      .def_readwrite("max_abs_acceleration_m_s2",
                     &wpg::SafetyEnvelopeParams::max_abs_acceleration_m_s2);
  py::class_<wpg::SafetyViolation>(m, "SafetyViolation")
      .def_property_readonly("quantity",
                             [](const wpg::SafetyViolation& v) { return std::string(v.quantity); })
      .def_readonly("value", &wpg::SafetyViolation::value)
      .def_readonly("limit", &wpg::SafetyViolation::limit)
      .def("message", &wpg::SafetyViolation::message);
  py::class_<wpg::SafetyEnvelope>(m, "SafetyEnvelope",
                                  "Limits on a stroke's exact peaks, checked before it is sent.")
      .def(py::init<wpg::SafetyEnvelopeParams>(), "params"_a = wpg::SafetyEnvelopeParams())
      .def_property_readonly("params", &wpg::SafetyEnvelope::params)
      .def("check", &wpg::SafetyEnvelope::check<W>, "waveform"_a,
           "The first violated limit, or None.");
}

void bind_rig(py::module_& m) {
  py::class_<wpg::StrokeRecord> record(
      m, "StrokeRecord",
      "What a rig measured in one trial. Its signals are numpy views of the record's storage "
      "(writable in place); assigning an array copies it in.");
  record.def(py::init<>())
      .def(py::init([](VectorXd z_command_m, VectorXd z_measured_m, VectorXd x_rad,
                       VectorXd force_n, double sample_rate_hz, double period_s, int periods,
                       double start_time_s, std::optional<VectorXd> time_s) {
             return wpg::StrokeRecord{.sample_rate_hz = sample_rate_hz,
                                      .start_time_s = start_time_s,
                                      .period_s = period_s,
                                      .periods = periods,
                                      .time_s = time_s.value_or(VectorXd()),
                                      .z_command_m = std::move(z_command_m),
                                      .z_measured_m = std::move(z_measured_m),
                                      .x_rad = std::move(x_rad),
                                      .force_n = std::move(force_n)};
           }),
           "z_command_m"_a, "z_measured_m"_a, "x_rad"_a, "force_n"_a, py::kw_only(),
           "sample_rate_hz"_a = 1000.0, "period_s"_a = 1.0, "periods"_a = 1, "start_time_s"_a = 0.0,
           "time_s"_a = py::none())
      .def_readwrite("sample_rate_hz", &wpg::StrokeRecord::sample_rate_hz)
      .def_readwrite("start_time_s", &wpg::StrokeRecord::start_time_s)
      .def_readwrite("period_s", &wpg::StrokeRecord::period_s)
      .def_readwrite("periods", &wpg::StrokeRecord::periods)
      .def("size", &wpg::StrokeRecord::size)
      .def("resize", &wpg::StrokeRecord::resize, "n"_a)
      .def("prepare", &wpg::StrokeRecord::prepare, "rate_hz"_a, "period"_a, "period_count"_a)
      .def("validate", &wpg::StrokeRecord::validate);
  const auto signal = [&record](const char* name, VectorXd wpg::StrokeRecord::*field) {
    record.def_property(
        name,
        py::cpp_function(
            [field](wpg::StrokeRecord& self) { return Eigen::Ref<VectorXd>(self.*field); },
            py::return_value_policy::reference_internal),
        [field](wpg::StrokeRecord& self, const VectorXd& v) { self.*field = v; });
  };
  signal("time_s", &wpg::StrokeRecord::time_s);
  signal("z_command_m", &wpg::StrokeRecord::z_command_m);
  signal("z_measured_m", &wpg::StrokeRecord::z_measured_m);
  signal("x_rad", &wpg::StrokeRecord::x_rad);
  signal("force_n", &wpg::StrokeRecord::force_n);

  py::class_<wpg::RigLimits>(m, "RigLimits")
      .def(kwargs_init<wpg::RigLimits>())
      .def_readwrite("max_abs_z_m", &wpg::RigLimits::max_abs_z_m)
      .def_readwrite("max_abs_velocity_m_s", &wpg::RigLimits::max_abs_velocity_m_s)
      .def_readwrite("max_abs_acceleration_m_s2", &wpg::RigLimits::max_abs_acceleration_m_s2)
      .def_readwrite("min_period_s", &wpg::RigLimits::min_period_s)
      .def_readwrite("max_period_s", &wpg::RigLimits::max_period_s)
      .def_readwrite("max_periods", &wpg::RigLimits::max_periods)
      .def("validate", &wpg::RigLimits::validate)
      .def(py::self == py::self);
  py::class_<wpg::RigInfo>(m, "RigInfo", "What a rig is: rate, plate mass, lever, limits.")
      .def(kwargs_init<wpg::RigInfo>())
      .def_readwrite("sample_rate_hz", &wpg::RigInfo::sample_rate_hz)
      .def_readwrite("plate_mass_kg", &wpg::RigInfo::plate_mass_kg)
      .def_readwrite("lever_radius_m", &wpg::RigInfo::lever_radius_m)
      .def_readwrite("limits", &wpg::RigInfo::limits)
      .def("validate", &wpg::RigInfo::validate)
      .def("samples_per_period", &wpg::RigInfo::samples_per_period, "period_s"_a)
      .def(py::self == py::self);
  py::class_<wpg::RunRequest>(m, "RunRequest",
                              "Play one period settling_periods + periods times, record the last "
                              "periods.")
      .def(kwargs_init<wpg::RunRequest>())
      .def_readwrite("period_s", &wpg::RunRequest::period_s)
      .def_readwrite("periods", &wpg::RunRequest::periods)
      .def_readwrite("settling_periods", &wpg::RunRequest::settling_periods);
  py::enum_<wpg::RigFaultCode>(m, "RigFaultCode")
      .value("timeout", wpg::RigFaultCode::timeout)
      .value("communication", wpg::RigFaultCode::communication)
      .value("tracking_error", wpg::RigFaultCode::tracking_error)
      .value("overload", wpg::RigFaultCode::overload)
      .value("emergency_stop", wpg::RigFaultCode::emergency_stop)
      .value("hardware", wpg::RigFaultCode::hardware);
  py::class_<wpg::RigFault>(m, "RigFault", "A fault during a run: a value, not an exception.")
      .def(py::init([](wpg::RigFaultCode code, bool recoverable, std::string detail) {
             return wpg::RigFault{code, recoverable, std::move(detail)};
           }),
           "code"_a = wpg::RigFaultCode::hardware, "recoverable"_a = false, "detail"_a = "")
      .def_readwrite("code", &wpg::RigFault::code)
      .def_readwrite("recoverable", &wpg::RigFault::recoverable)
      .def_readwrite("detail", &wpg::RigFault::detail);
  py::class_<wpg::RigStatus>(m, "RigStatus", "The outcome of run() or stop(): ok, or a fault.")
      .def(py::init<>())
      .def(py::init<wpg::RigFault>(), "fault"_a)
      .def("ok", &wpg::RigStatus::ok)
      .def("__bool__", &wpg::RigStatus::ok)
      .def_property_readonly("fault", [](const wpg::RigStatus& s) {
        return s.ok() ? std::optional<wpg::RigFault>() : s.fault();
      });
  m.def(
      "check_trajectory",
      [](const wpg::RigInfo& info, const Setpoints& setpoints, const wpg::RunRequest& request,
         double held_z_m) { wpg::check_trajectory(info, span_of(setpoints), request, held_z_m); },
      "info"_a, "setpoints"_a, "request"_a, "held_z_m"_a = 0.0,
      "The check every rig applies before a run: raises TrajectoryRejected naming the problem.");

  py::enum_<wpg::Medium>(m, "Medium")
      .value("water", wpg::Medium::water)
      .value("air", wpg::Medium::air);
  py::class_<wpg::MockPlateParams> mock_params(m, "MockPlateParams",
                                               "Parameters of MockPlate (docs/mock-plate.md); "
                                               "keyword arguments set fields.");
  mock_params.def(kwargs_init<wpg::MockPlateParams>())
      .def("noise_free", &wpg::MockPlateParams::noise_free)
      .def("validate", &wpg::MockPlateParams::validate)
      .def_readwrite("seed", &wpg::MockPlateParams::seed)
      .def_readwrite("medium", &wpg::MockPlateParams::medium)
      .def_readwrite("limits", &wpg::MockPlateParams::limits);
#define WPG_FIELD(name) mock_params.def_readwrite(#name, &wpg::MockPlateParams::name)
  WPG_FIELD(length_m);
  WPG_FIELD(chord_m);
  WPG_FIELD(thickness_m);
  WPG_FIELD(plate_density_kg_m3);
  WPG_FIELD(hub_inertia_kg_m2);
  WPG_FIELD(heave_drag_coefficient);
  WPG_FIELD(added_mass_coefficient);
  WPG_FIELD(thrust_coefficient);
  WPG_FIELD(edge_drag_coefficient);
  WPG_FIELD(turbulence_intensity);
  WPG_FIELD(turbulence_time_s);
  WPG_FIELD(bearing_coulomb_torque_n_m);
  WPG_FIELD(bearing_viscous_n_m_s);
  WPG_FIELD(bearing_smoothing_rad_s);
  WPG_FIELD(servo_bandwidth_hz);
  WPG_FIELD(servo_damping);
  WPG_FIELD(max_tracking_error_m);
  WPG_FIELD(sample_rate_hz);
  WPG_FIELD(substeps);
  WPG_FIELD(z_resolution_m);
  WPG_FIELD(x_resolution_rad);
  WPG_FIELD(force_noise_n);
  WPG_FIELD(force_offset_n);
  WPG_FIELD(fault_probability);
#undef WPG_FIELD
  py::class_<wpg::MockPlateState>(m, "MockPlateState")
      .def_readonly("time_s", &wpg::MockPlateState::time_s)
      .def_readonly("z_m", &wpg::MockPlateState::z_m)
      .def_readonly("velocity_m_s", &wpg::MockPlateState::velocity_m_s)
      .def_readonly("angle_rad", &wpg::MockPlateState::angle_rad)
      .def_readonly("angular_speed_rad_s", &wpg::MockPlateState::angular_speed_rad_s);
  py::class_<wpg::MockPlateTruth>(m, "MockPlateTruth")
      .def_readonly("energy_j", &wpg::MockPlateTruth::energy_j)
      .def_readonly("distance_rad", &wpg::MockPlateTruth::distance_rad)
      .def_readonly("mean_angular_speed_rad_s", &wpg::MockPlateTruth::mean_angular_speed_rad_s)
      .def_readonly("max_tracking_error_m", &wpg::MockPlateTruth::max_tracking_error_m)
      .def_readonly("cost_of_transport", &wpg::MockPlateTruth::cost_of_transport)
      .def_readonly("reward", &wpg::MockPlateTruth::reward);

  py::class_<wpg::MockPlate>(m, "MockPlate", "The simulated heaving plate, a rig.")
      .def(py::init<wpg::MockPlateParams>(), "params"_a = wpg::MockPlateParams())
      .def("info", &wpg::MockPlate::info, py::return_value_policy::copy)
      .def_property_readonly("params", &wpg::MockPlate::params)
      .def_property_readonly("state", &wpg::MockPlate::state)
      .def_property_readonly("truth", &wpg::MockPlate::truth,
                             "What really happened in the last run's recorded periods.")
      .def("run", &run_rig<wpg::MockPlate>, "setpoints"_a, "request"_a, "record"_a,
           "Plays the trajectory and fills `record`; TrajectoryRejected before anything moves "
           "for a stroke beyond the limits; a fault is returned in the RigStatus.")
      .def("stop", &wpg::MockPlate::stop)
      .def("reset", &wpg::MockPlate::reset, "seed"_a)
      .def("spin", &wpg::MockPlate::spin, "angular_speed_rad_s"_a)
      .def("save", &saved<wpg::MockPlate>, "The whole state as exact text.")
      .def("load", &load_text<wpg::MockPlate>, "text"_a);

  py::class_<wpg::PlateDriverParams>(m, "PlateDriverParams")
      .def(kwargs_init<wpg::PlateDriverParams>())
      .def_readwrite("connect_timeout_ms", &wpg::PlateDriverParams::connect_timeout_ms)
      .def_readwrite("reply_timeout_ms", &wpg::PlateDriverParams::reply_timeout_ms)
      .def_readwrite("retries", &wpg::PlateDriverParams::retries)
      .def_readwrite("silence_timeout_ms", &wpg::PlateDriverParams::silence_timeout_ms)
      .def_readwrite("heartbeat_period_ms", &wpg::PlateDriverParams::heartbeat_period_ms)
      .def_readwrite("watchdog_ms", &wpg::PlateDriverParams::watchdog_ms);
  py::class_<wpg::PlateDriverStats>(m, "PlateDriverStats")
      .def_readonly("frames_sent", &wpg::PlateDriverStats::frames_sent)
      .def_readonly("frames_received", &wpg::PlateDriverStats::frames_received)
      .def_readonly("bad_frames", &wpg::PlateDriverStats::bad_frames)
      .def_readonly("duplicate_frames", &wpg::PlateDriverStats::duplicate_frames)
      .def_readonly("lost_frames", &wpg::PlateDriverStats::lost_frames)
      .def_readonly("retries", &wpg::PlateDriverStats::retries)
      .def_readonly("requested_samples", &wpg::PlateDriverStats::requested_samples)
      .def_readonly("lost_samples", &wpg::PlateDriverStats::lost_samples);
  py::class_<wpg::PlateDriver>(m, "PlateDriver",
                               "A real rig over the wire protocol (docs/protocol.md), a rig.")
      .def(py::init([](const std::string& address, const wpg::PlateDriverParams& params) {
             const py::gil_scoped_release nogil;
             return std::make_unique<wpg::PlateDriver>(wpg::PlateDriver::open(address, params));
           }),
           "address"_a, "params"_a = wpg::PlateDriverParams(),
           "Connects to tcp://HOST:PORT or serial:/dev/...@BAUD and shakes hands.")
      .def("info", &wpg::PlateDriver::info, py::return_value_policy::copy)
      .def_property_readonly("params", &wpg::PlateDriver::params)
      .def("stats", &wpg::PlateDriver::stats)
      .def("run", &run_rig<wpg::PlateDriver>, "setpoints"_a, "request"_a, "record"_a)
      .def("stop", &wpg::PlateDriver::stop, py::call_guard<py::gil_scoped_release>())
      .def("emergency_stop", &wpg::PlateDriver::emergency_stop,
           py::call_guard<py::gil_scoped_release>())
      .def("clear_fault", &wpg::PlateDriver::clear_fault, py::call_guard<py::gil_scoped_release>());
}

void bind_reward(py::module_& m) {
  py::enum_<wpg::TareMode>(m, "TareMode")
      .value("none", wpg::TareMode::none)
      .value("mean_over_periods", wpg::TareMode::mean_over_periods);
  py::enum_<wpg::CostOfTransportStatus>(m, "CostOfTransportStatus")
      .value("ok", wpg::CostOfTransportStatus::ok)
      .value("no_energy", wpg::CostOfTransportStatus::no_energy);
  py::class_<wpg::CostOfTransportParams> params(m, "CostOfTransportParams");
  params.def(kwargs_init<wpg::CostOfTransportParams>())
      .def_static("of_rig", &wpg::CostOfTransportParams::of_rig, "info"_a);
#define WPG_FIELD(name) params.def_readwrite(#name, &wpg::CostOfTransportParams::name)
  WPG_FIELD(plate_mass_kg);
  WPG_FIELD(gravity_m_s2);
  WPG_FIELD(lever_radius_m);
  WPG_FIELD(lowpass_cutoff_hz);
  WPG_FIELD(lowpass_order);
  WPG_FIELD(settling_periods);
  WPG_FIELD(tare);
  WPG_FIELD(energy_floor_j);
#undef WPG_FIELD
  py::class_<wpg::PeriodWindow>(m, "PeriodWindow")
      .def_readonly("start_s", &wpg::PeriodWindow::start_s)
      .def_readonly("period_s", &wpg::PeriodWindow::period_s)
      .def_readonly("periods", &wpg::PeriodWindow::periods)
      .def("end_s", &wpg::PeriodWindow::end_s);
  using B = wpg::CostOfTransportBreakdown;
  py::class_<B>(m, "CostOfTransportBreakdown", "Totals and per-period values of paper eq. (1).")
      .def_readonly("status", &B::status)
      .def_readonly("energy_j", &B::energy_j)
      .def_readonly("distance_m", &B::distance_m)
      .def_readonly("weight_n", &B::weight_n)
      .def_readonly("tare_force_n", &B::tare_force_n)
      .def_readonly("window", &B::window)
      .def_readonly("period_energy_j", &B::period_energy_j)
      .def_readonly("period_distance_m", &B::period_distance_m)
      .def("reward", &B::reward, "m g d / E (0 for no_energy).")
      .def("cost", &B::cost, "E / (m g d) (NaN for no_energy).");
  const auto unlocked = [](auto method) {
    return [method](wpg::CostOfTransport& c, const wpg::StrokeRecord& r) {
      const py::gil_scoped_release nogil;
      return method(c, r);
    };
  };
  py::class_<wpg::CostOfTransport>(m, "CostOfTransport",
                                   "Paper eq. (1) from a StrokeRecord: filter, differentiate, "
                                   "integrate; the reward is 1 / c_mt.")
      .def(py::init<wpg::CostOfTransportParams>(), "params"_a = wpg::CostOfTransportParams())
      .def_static("of_rig", &wpg::CostOfTransport::of_rig, "info"_a)
      .def_property_readonly("params", &wpg::CostOfTransport::params)
      .def("evaluate", unlocked([](wpg::CostOfTransport& c, const wpg::StrokeRecord& r) {
             return B(c.evaluate(r));
           }),
           "record"_a, "The breakdown; InvalidArgument for a record that cannot be scored.")
      .def("reward", unlocked([](wpg::CostOfTransport& c, const wpg::StrokeRecord& r) {
             return c.reward(r);
           }),
           "record"_a)
      .def("cost",
           unlocked([](wpg::CostOfTransport& c, const wpg::StrokeRecord& r) { return c.cost(r); }),
           "record"_a);
  m.def("cost_of_transport", &wpg::cost_of_transport, "energy_j"_a, "weight_n"_a, "distance_m"_a,
        "E / (W d), paper eq. (1).");
  m.def("transport_reward", &wpg::transport_reward, "energy_j"_a, "weight_n"_a, "distance_m"_a,
        "W d / E.");
}

void bind_learning(py::module_& m) {
  py::class_<wpg::LearnerParams>(m, "LearnerParams", "The settings of a Learner's run.")
      .def(kwargs_init<wpg::LearnerParams>())
      .def_readwrite("trials", &wpg::LearnerParams::trials)
      .def_readwrite("periods_per_trial", &wpg::LearnerParams::periods_per_trial)
      .def_readwrite("settling_periods", &wpg::LearnerParams::settling_periods)
      .def_readwrite("max_consecutive_faults", &wpg::LearnerParams::max_consecutive_faults)
      .def_readwrite("seed", &wpg::LearnerParams::seed)
      .def_readwrite("envelope", &wpg::LearnerParams::envelope)
      .def_readwrite("durable", &wpg::LearnerParams::durable)
      .def_readwrite("config", &wpg::LearnerParams::config);
  py::enum_<wpg::TrialStatus>(m, "TrialStatus")
      .value("ok", wpg::TrialStatus::ok)
      .value("rejected", wpg::TrialStatus::rejected)
      .value("invalid_measurement", wpg::TrialStatus::invalid_measurement)
      .value("rig_fault", wpg::TrialStatus::rig_fault);
  py::enum_<wpg::StopReason>(m, "StopReason")
      .value("completed", wpg::StopReason::completed)
      .value("callback", wpg::StopReason::callback)
      .value("rig_fault", wpg::StopReason::rig_fault);
  using T = wpg::TrialResult;
  py::class_<T>(m, "TrialResult", "What one trial did, as logged.")
      .def_readonly("trial", &T::trial)
      .def_readonly("status", &T::status)
      .def_readonly("reward", &T::reward)
      .def_readonly("baseline", &T::baseline)
      .def_readonly("diagnostics", &T::diagnostics)
      .def_readonly("w", &T::w)
      .def_readonly("z", &T::z)
      .def_readonly("detail", &T::detail)
      .def_readonly("fault", &T::fault);
  using S = wpg::RunSummary;
  py::class_<S>(m, "RunSummary")
      .def_readonly("reason", &S::reason)
      .def_readonly("trials", &S::trials)
      .def_readonly("ok", &S::ok)
      .def_readonly("rejected", &S::rejected)
      .def_readonly("invalid", &S::invalid)
      .def_readonly("faults", &S::faults)
      .def_readonly("fault", &S::fault);

  py::class_<AnyLearner>(
      m, "Learner",
      "The trial loop of paper sec. 6 for the SymmetricStroke over a rig: a MockPlate, a "
      "PlateDriver or any Python object with info(), run(setpoints, request, record) and "
      "stop(). Envelope, CSV trial log, exact checkpoint after every trial, resume, callbacks.")
      .def(py::init<py::object, const wpg::SymmetricStroke&, const AnyWeightPerturbation&,
                    const wpg::LearnerParams&, const std::optional<wpg::CostOfTransport>&>(),
           "rig"_a, "policy"_a, "optimizer"_a, "params"_a = wpg::LearnerParams(),
           "reward"_a = py::none(),
           "The reward defaults to CostOfTransport.of_rig(rig.info()). InvalidArgument for bad "
           "settings.")
      .def(
          "set_log",
          [](AnyLearner& l, const std::filesystem::path& path, bool overwrite) {
            l.visit([&](auto& x) { x.set_log(path, overwrite); });
          },
          "path"_a, "overwrite"_a = false)
      .def(
          "set_checkpoint",
          [](AnyLearner& l, const std::filesystem::path& path) {
            l.visit([&](auto& x) { x.set_checkpoint(path); });
          },
          "path"_a)
      .def(
          "resume", [](AnyLearner& l) { l.visit([](auto& x) { x.resume(); }); },
          "Restores the state from the checkpoint set by set_checkpoint().")
      .def("run", &AnyLearner::run, "callback"_a = py::none(),
           "Runs the trials; callback(TrialResult) after each, False stops the run. A Python "
           "rig's exception stops the rig and propagates.")
      .def_property_readonly("trials_done",
                             [](const AnyLearner& l) {
                               return l.visit([](const auto& x) { return x.trials_done(); });
                             })
      .def_property_readonly(
          "optimizer",
          [](const AnyLearner& l) { return l.visit([](const auto& x) { return x.optimizer(); }); })
      .def_property_readonly(
          "policy",
          [](const AnyLearner& l) { return l.visit([](const auto& x) { return x.policy(); }); })
      .def_property_readonly("last_result",
                             [](const AnyLearner& l) {
                               return l.visit([](const auto& x) { return x.last_result(); });
                             })
      .def_property_readonly(
          "log_header",
          [](const AnyLearner& l) { return l.visit([](const auto& x) { return x.log_header(); }); })
      .def(
          "save",
          [](const AnyLearner& l) { return l.visit([](const auto& x) { return saved(x); }); },
          "The learner's whole state as exact text (the checkpoint's body).")
      .def(
          "restore",
          [](AnyLearner& l, const std::string& text) {
            std::istringstream is(text);
            l.visit([&](auto& x) { x.restore(is); });
          },
          "text"_a);
}

void bind_snr(py::module_& snr) {
  namespace s = wpg::snr;
  py::class_<s::QuadraticModel>(snr, "QuadraticModel",
                                "J(w0 + z) = J0 + g.z + (h/2)|z|^2 with noise and a baseline "
                                "error, the model of the closed forms.")
      .def(kwargs_init<s::QuadraticModel>())
      .def_readwrite("dim", &s::QuadraticModel::dim)
      .def_readwrite("gradient_norm", &s::QuadraticModel::gradient_norm)
      .def_readwrite("curvature", &s::QuadraticModel::curvature)
      .def_readwrite("noise_variance", &s::QuadraticModel::noise_variance)
      .def_readwrite("baseline_error", &s::QuadraticModel::baseline_error)
      .def("validate", &s::QuadraticModel::validate);
  py::class_<s::UpdatePower>(snr, "UpdatePower")
      .def(kwargs_init<s::UpdatePower>())
      .def_readwrite("parallel", &s::UpdatePower::parallel)
      .def_readwrite("perpendicular", &s::UpdatePower::perpendicular)
      .def_readwrite("mean_norm_sq", &s::UpdatePower::mean_norm_sq);
  py::class_<s::Optimum>(snr, "Optimum")
      .def_readonly("parameter", &s::Optimum::parameter)
      .def_readonly("magnitude", &s::Optimum::magnitude)
      .def_readonly("snr", &s::Optimum::snr);
  py::class_<s::Estimate>(snr, "Estimate")
      .def_readonly("value", &s::Estimate::value)
      .def_readonly("standard_error", &s::Estimate::standard_error)
      .def_readonly("low", &s::Estimate::low)
      .def_readonly("high", &s::Estimate::high);
  py::class_<s::MonteCarloResult>(snr, "MonteCarloResult")
      .def_readonly("snr", &s::MonteCarloResult::snr)
      .def_readonly("snr_about_mean", &s::MonteCarloResult::snr_about_mean)
      .def_readonly("power", &s::MonteCarloResult::power)
      .def_readonly("samples", &s::MonteCarloResult::samples)
      .def_property_readonly(
          "kernel", [](const s::MonteCarloResult& r) { return s::kernel_name(r.kernel); },
          "The kernel that drew the samples: \"portable\" or \"avx512\".");
  snr.def("snr", &s::snr, "power"_a, "Paper eq. (5) from the update power.");
  snr.def("snr_about_mean", &s::snr_about_mean, "power"_a);
  snr.def("snr_from_phi", &s::snr_from_phi, "dim"_a, "phi"_a);
  snr.def("noiseless_first_order_snr", &s::noiseless_first_order_snr, "dim"_a);
  snr.def("paper_eq14_phi", &s::paper_eq14_phi, "baseline_error"_a, "noise_std"_a, "sigma"_a,
          "gradient_norm"_a);
  snr.def("gaussian_phi", &s::gaussian_phi, "model"_a, "sigma"_a);
  snr.def("shell_phi", &s::shell_phi, "model"_a, "radius"_a);
  snr.def("gaussian_update_power", &s::gaussian_update_power, "model"_a, "sigma"_a);
  snr.def("shell_update_power", &s::shell_update_power, "model"_a, "radius"_a);
  snr.def("optimal_gaussian", &s::optimal_gaussian, "model"_a);
  snr.def("optimal_shell", &s::optimal_shell, "model"_a);

  py::class_<QuadraticCost>(
      snr, "QuadraticCost",
      "The built-in cost J(w) = value + g.(w - center) + (h/2)|w - center|^2, "
      "evaluated in C++ by monte_carlo (on every thread).")
      .def(py::init([](VectorXd center, VectorXd gradient, double curvature, double value) {
             if (gradient.size() != center.size())
               wpg::detail::fail("snr.QuadraticCost", "gradient size",
                                 "center's size " + std::to_string(center.size()), gradient.size());
             return QuadraticCost{std::move(center), std::move(gradient), curvature, value};
           }),
           "center"_a, "gradient"_a, "curvature"_a = 0.0, "value"_a = 0.0)
      .def(
          "__call__",
          [](const QuadraticCost& c,
             const Eigen::Ref<
                 const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& w) {
            VectorXd out(w.rows());
            for (Eigen::Index i = 0; i < w.rows(); ++i)
              out(i) = c(w.row(i).transpose());
            return out;
          },
          "w"_a, "J of each row of an (M, N) array.");

  snr.def(
      "monte_carlo",
      [](const py::object& sampler_arg, const py::object& cost, const VectorXd& w0,
         std::uint64_t samples, std::uint64_t seed, wpg::Index batches, unsigned threads,
         double noise_std, std::optional<double> baseline, std::optional<VectorXd> gradient,
         double fd_step, double interval_z, bool exact_noise, bool control_variates,
         const std::string& kernel) {
        const wpg::snr::MonteCarloParams<> params{.samples = samples,
                                                  .seed = seed,
                                                  .batches = batches,
                                                  .threads = threads,
                                                  .noise_std = noise_std,
                                                  .baseline = baseline,
                                                  .gradient = std::move(gradient),
                                                  .fd_step = fd_step,
                                                  .interval_z = interval_z,
                                                  .exact_noise = exact_noise,
                                                  .control_variates = control_variates,
                                                  .kernel = kernel_of(kernel)};
        return std::visit(
            [&](const auto& sampler) {
              if (py::isinstance<QuadraticCost>(cost))
                return monte_carlo_cpp(sampler, cost.cast<QuadraticCost>(), w0, params);
              if (!py::isinstance<py::function>(cost))
                throw py::type_error(
                    "snr.monte_carlo: cost must be a snr.QuadraticCost or a "
                    "callable taking an (M, N) array of points");
              const auto callable = cost.cast<py::function>();
              return monte_carlo_batched(sampler, callable, w0, params);
            },
            any_sampler(sampler_arg));
      },
      "sampler"_a, "cost"_a, "w0"_a, py::kw_only(), "samples"_a = 100000, "seed"_a = 1,
      "batches"_a = 64, "threads"_a = 1, "noise_std"_a = 0.0, "baseline"_a = py::none(),
      "gradient"_a = py::none(), "fd_step"_a = 1e-5, "interval_z"_a = 1.96, "exact_noise"_a = false,
      "control_variates"_a = false, "kernel"_a = "automatic",
      "The Monte-Carlo SNR of the update at w0 (paper eqs. (5), (6), (13)). `exact_noise` and "
      "`control_variates` reduce the variance (docs/snr.md, \"Variance reduction\"); `kernel` is "
      "\"automatic\" (AVX-512 where the CPU has it), \"portable\" or \"avx512\" (docs/snr.md, "
      "\"Kernels\"). `cost` is a "
      "snr.QuadraticCost (C++, `threads` honoured) or a Python callable that takes points as one "
      "read-only (M, N) array, M up to 4096 (a view valid during the call only: copy it to keep "
      "it), and returns their M values (on one thread; the result is the same for any `threads`).");
}

}  // namespace

PYBIND11_MODULE(_wpg, m) {
  m.doc() = "wpg: model-free policy-gradient learning on physical rigs (docs/python.md).";
  bind_core(m);
  bind_sampling(m);
  bind_policy(m);
  bind_rig(m);
  bind_reward(m);
  bind_learning(m);
  auto snr = m.def_submodule("snr", "The SNR closed forms and the Monte-Carlo estimator.");
  bind_snr(snr);
}
