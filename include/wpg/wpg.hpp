/// @file
/// @brief The umbrella header: the only include a user of wpg needs.
#pragma once

#include <wpg/baseline/baseline.hpp>
#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/core/types.hpp>
#include <wpg/learning/learner.hpp>
#include <wpg/learning/stroke_learning.hpp>
#include <wpg/learning/weight_perturbation.hpp>
#include <wpg/policy/periodic_cubic_spline.hpp>
#include <wpg/policy/safety_envelope.hpp>
#include <wpg/policy/symmetric_stroke.hpp>
#include <wpg/reward/cost_of_transport.hpp>
#include <wpg/reward/lowpass.hpp>
#include <wpg/reward/sampled_calculus.hpp>
#include <wpg/rig/mock_plate.hpp>
#include <wpg/rig/rig_interface.hpp>
#include <wpg/rig/stroke_record.hpp>
#include <wpg/sampling/antithetic.hpp>
#include <wpg/sampling/gaussian_sampler.hpp>
#include <wpg/sampling/sampler.hpp>
#include <wpg/sampling/shell_sampler.hpp>
#include <wpg/snr/analytic.hpp>
#include <wpg/snr/monte_carlo.hpp>
