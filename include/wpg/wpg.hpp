/// @file
/// @brief The umbrella header: all of wpg but the driver wing, portable (the C++ standard library
/// and Eigen only). Talking to a real rig over TCP or a serial line is the opt-in POSIX wing,
/// <wpg/driver.hpp>.
#pragma once

#include <wpg/baseline/baseline.hpp>
#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/core/types.hpp>
#include <wpg/learning/checkpoint.hpp>
#include <wpg/learning/learner.hpp>
#include <wpg/learning/learner_params.hpp>
#include <wpg/learning/optimizer.hpp>
#include <wpg/learning/snr_tuned.hpp>
#include <wpg/learning/stroke_learning.hpp>
#include <wpg/learning/trial.hpp>
#include <wpg/learning/trial_log.hpp>
#include <wpg/learning/weight_perturbation.hpp>
#include <wpg/policy/periodic_cubic_spline.hpp>
#include <wpg/policy/policy.hpp>
#include <wpg/policy/safety_envelope.hpp>
#include <wpg/policy/symmetric_stroke.hpp>
#include <wpg/reward/cost_of_transport.hpp>
#include <wpg/reward/lowpass.hpp>
#include <wpg/reward/reward.hpp>
#include <wpg/reward/sampled_calculus.hpp>
#include <wpg/rig/mock_plate.hpp>
#include <wpg/rig/mock_plate_params.hpp>
#include <wpg/rig/rig_interface.hpp>
#include <wpg/rig/stroke_record.hpp>
#include <wpg/sampling/antithetic.hpp>
#include <wpg/sampling/gaussian_sampler.hpp>
#include <wpg/sampling/sampler.hpp>
#include <wpg/sampling/shell_sampler.hpp>
#include <wpg/snr/analytic.hpp>
#include <wpg/snr/monte_carlo.hpp>
