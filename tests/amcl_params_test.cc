// AMCL parameters: defaults, YAML with ROS names and nav2 aliases, errors at the edge.
#include <gtest/gtest.h>

#include <string>

#include "localization/amcl_params.h"
#include "tests/test_util.h"
#include "worlds/input_error.h"

namespace semloc {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseAmclParams(yaml, "amcl.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(AmclParams, DefaultsAreNav2s) {
  const AmclParams p;
  EXPECT_EQ(p.min_particles, 500);
  EXPECT_EQ(p.max_particles, 2000);
  EXPECT_EQ(p.kld_err, 0.05);
  EXPECT_EQ(p.kld_z, 0.99);
  EXPECT_EQ(p.odom_alpha1, 0.2);
  EXPECT_EQ(p.odom_alpha4, 0.2);
  EXPECT_EQ(p.laser_z_hit, 0.5);
  EXPECT_EQ(p.laser_z_rand, 0.5);
  EXPECT_EQ(p.laser_sigma_hit, 0.2);
  EXPECT_EQ(p.laser_likelihood_max_dist, 2.0);
  EXPECT_EQ(p.laser_max_beams, 60);
  EXPECT_EQ(p.laser_model_type, LaserModelType::kLikelihoodField);
  EXPECT_EQ(p.update_min_d, 0.25);
  EXPECT_EQ(p.update_min_a, 0.2);
  EXPECT_EQ(p.resample_interval, 1);
  EXPECT_EQ(p.recovery_alpha_slow, 0.0);
  EXPECT_EQ(p.recovery_alpha_fast, 0.0);
  EXPECT_EQ(p.num_threads, 1);
  EXPECT_NO_THROW(CheckAmclParams(p, "defaults"));
}

TEST(AmclParams, ReadsRosNamesAndNav2Aliases) {
  const AmclParams p = ParseAmclParams(
      "min_particles: 100\n"
      "max_particles: 30000\n"
      "pf_err: 0.02\n"
      "pf_z: 0.95\n"
      "alpha1: 0.1\n"
      "odom_alpha2: 0.05\n"
      "max_beams: 180\n"
      "z_hit: 0.9\n"
      "laser_z_rand: 0.1\n"
      "sigma_hit: 0.1\n"
      "laser_model_type: likelihood_field_prob\n"
      "update_min_a: 0.5\n"
      "resample_interval: 2\n"
      "recovery_alpha_slow: 0.001\n"
      "recovery_alpha_fast: 0.1\n"
      "num_threads: 2\n",
      "amcl.yaml");
  EXPECT_EQ(p.min_particles, 100);
  EXPECT_EQ(p.max_particles, 30000);
  EXPECT_EQ(p.kld_err, 0.02);
  EXPECT_EQ(p.kld_z, 0.95);
  EXPECT_EQ(p.odom_alpha1, 0.1);
  EXPECT_EQ(p.odom_alpha2, 0.05);
  EXPECT_EQ(p.odom_alpha3, 0.2);  // untouched
  EXPECT_EQ(p.laser_max_beams, 180);
  EXPECT_EQ(p.laser_z_hit, 0.9);
  EXPECT_EQ(p.laser_z_rand, 0.1);
  EXPECT_EQ(p.laser_sigma_hit, 0.1);
  EXPECT_EQ(p.laser_model_type, LaserModelType::kLikelihoodFieldProb);
  EXPECT_EQ(p.update_min_a, 0.5);
  EXPECT_EQ(p.resample_interval, 2);
  EXPECT_EQ(p.recovery_alpha_slow, 0.001);
  EXPECT_EQ(p.num_threads, 2);
  EXPECT_EQ(ParseAmclParams("laser_model_type: beam\n", "a").laser_model_type,
            LaserModelType::kBeam);
}

TEST(AmclParams, LoadsAFile) {
  testing::TempDir dir("amcl_params");
  testing::WriteFile(dir.File("p.yaml"), "# tuned\nkld_err: 0.01\nupdate_min_d: 0.1\n");
  const AmclParams p = LoadAmclParams(dir.File("p.yaml"));
  EXPECT_EQ(p.kld_err, 0.01);
  EXPECT_EQ(p.update_min_d, 0.1);
  EXPECT_THROW(LoadAmclParams(dir.File("missing.yaml")), InputError);
}

// The parameter set shipped for the paper's robot (ROBOTIS's ROS 1 amcl.launch for the
// TurtleBot3) loads and differs from nav2's defaults where that launch file does.
TEST(AmclParams, ShippedTurtlebot3Ros1SetLoads) {
  const AmclParams p =
      LoadAmclParams(std::string(SEMLOC_SOURCE_DIR) + "/params/turtlebot3_ros1_amcl.yaml");
  EXPECT_EQ(p.laser_max_beams, 180);
  EXPECT_DOUBLE_EQ(p.laser_max_range, 3.5);
  EXPECT_DOUBLE_EQ(p.kld_err, 0.02);
  EXPECT_DOUBLE_EQ(p.update_min_d, 0.20);
  EXPECT_DOUBLE_EQ(p.odom_alpha1, 0.1);
  EXPECT_DOUBLE_EQ(p.odom_alpha4, 0.1);
  EXPECT_DOUBLE_EQ(p.laser_z_hit, 0.5);
  EXPECT_EQ(p.laser_model_type, LaserModelType::kLikelihoodField);
}

TEST(AmclParams, ErrorsNameFileLineAndField) {
  EXPECT_EQ(ErrorOf("kld_err: 0.05\nmax_particle: 10\n"),
            "amcl.yaml:2: max_particle: unknown field 'max_particle'");
  EXPECT_EQ(ErrorOf("kld_err: 0.05\nkld_z: 1.5\n"),
            "amcl.yaml:2: kld_z: must be in (0.5, 1), got 1.5");
  EXPECT_EQ(ErrorOf("min_particles: 0\n"),
            "amcl.yaml:1: min_particles: must be an integer in [1, 10000000], got 0");
  EXPECT_EQ(ErrorOf("min_particles: many\n"),
            "amcl.yaml:1: min_particles: expected an integer, got 'many'");
  EXPECT_EQ(ErrorOf("kld_err: 0.05\npf_err: 0.01\n"),
            "amcl.yaml:2: pf_err: given twice, as 'kld_err' and as its alias 'pf_err'");
  EXPECT_EQ(ErrorOf("min_particles: 600\nmax_particles: 500\n"),
            "amcl.yaml:2: max_particles: must be >= min_particles (600), got 500");
  EXPECT_EQ(ErrorOf("laser_model_type: ray\n"),
            "amcl.yaml:1: laser_model_type: unknown laser model 'ray' (expected "
            "likelihood_field, likelihood_field_prob or beam)");
  EXPECT_EQ(ErrorOf("recovery_alpha_slow: 0.1\nrecovery_alpha_fast: 0.01\n"),
            "amcl.yaml:2: recovery_alpha_fast: must exceed recovery_alpha_slow when recovery "
            "is on (0 <= alpha_slow << alpha_fast)");
  EXPECT_EQ(ErrorOf("odom_alpha3: -0.1\n"),
            "amcl.yaml:1: odom_alpha3: must be in [0, inf), got -0.1");
  EXPECT_EQ(ErrorOf("laser_max_beams: 1\n"),
            "amcl.yaml:1: laser_max_beams: must be an integer in [2, 100000], got 1");
  EXPECT_EQ(ErrorOf("- 1\n- 2\n"),
            "amcl.yaml:1: (document): expected a mapping of AMCL parameter names to values");
  // Checks of parameters built in code name the source and the field.
  AmclParams p;
  p.laser_sigma_hit = 0.0;
  try {
    CheckAmclParams(p, "semloc localize");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "semloc localize: laser_sigma_hit: must be in (0, inf), got 0");
  }
}

}  // namespace
}  // namespace semloc
