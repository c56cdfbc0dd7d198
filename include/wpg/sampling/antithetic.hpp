/// @file
/// @brief Antithetic pairs: z from an inner sampler, then -z.
#pragma once

#include <istream>
#include <ostream>
#include <random>
#include <utility>

#include <wpg/core/types.hpp>
#include <wpg/detail/text_io.hpp>
#include <wpg/sampling/sampler.hpp>
#include <wpg/sampling/shell_sampler.hpp>

namespace wpg {

/// Yields z drawn from `S`, then -z, then a fresh z, and so on. Odd moments of every pair cancel
/// exactly, which removes the J(w) term of the WP update in pairs. The remembered z is state, and
/// save()/load() carry it so that a resumed run continues mid-pair.
///
/// The pairing is by draw, not by evaluation: a trial whose candidate is discarded
/// (WeightPerturbation::discard(): a rejected stroke, a rig fault) has still used its draw, so
/// the next evaluated update may be the mirror of one that never happened. Every draw is still
/// distributed as S, so the mean update is unchanged; only the exact cancellation of that pair is
/// lost.
template <Sampler S>
class Antithetic {
 public:
  static constexpr int Dim = S::Dim;

  explicit Antithetic(S inner) : m_inner(std::move(inner)) { m_last.setZero(m_inner.dim()); }

  Index dim() const noexcept { return m_inner.dim(); }
  double component_variance() const noexcept { return m_inner.component_variance(); }
  const S& inner() const noexcept { return m_inner; }
  /// True when the next draw is the mirror -z of the previous one.
  bool mirror_pending() const noexcept { return m_mirror_pending; }

  template <std::uniform_random_bit_generator G>
  void draw(G& rng, Vector<Dim>& out) {
    if (m_mirror_pending) {
      out = -m_last;
    } else {
      m_inner.draw(rng, m_last);
      out = m_last;
    }
    m_mirror_pending = !m_mirror_pending;
  }

  /// Convenience form of draw(). Allocates when the dimension is dynamic.
  template <std::uniform_random_bit_generator G>
  Vector<Dim> operator()(G& rng) {
    Vector<Dim> z;
    draw(rng, z);
    return z;
  }

  void save(std::ostream& os) const {
    m_inner.save(os);
    detail::write_count(os, "antithetic.mirror_pending", m_mirror_pending ? 1 : 0);
    detail::write_vector(os, "antithetic.last", m_last);
  }

  void load(std::istream& is) {
    S inner = m_inner;
    inner.load(is);
    const auto pending = detail::read_count_field(is, "antithetic.mirror_pending");
    Vector<Dim> last = m_last;
    detail::read_vector(is, "antithetic.last", last);
    if (pending > 1 || !last.allFinite()) {
      throw FormatError("state: antithetic sampler state does not match this sampler");
    }
    m_inner = std::move(inner);
    m_mirror_pending = pending == 1;
    m_last = last;
  }

 private:
  S m_inner;
  Vector<Dim> m_last;
  bool m_mirror_pending = false;
};

static_assert(Sampler<Antithetic<ShellSampler<5>>>);

}  // namespace wpg
