// semloc demo [-o DIR]: the whole idea in one command (README's first command). Generates the
// paper's world of four similar rooms, builds its semantic grid map, runs amcl and semantic+
// from the same start and writes the side-by-side video, snapshots, the semantic map picture
// and a short report into DIR. Each step is the public command a user would type, run as a
// child process of this binary, so the demo shows exactly what those commands do.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/cli_common.h"
#include "worlds/atomic_file.h"
#include "worlds/input_error.h"

namespace semloc::cli {

namespace {

// Runs this executable with `args`; throws naming the step when it fails.
void RunStep(const std::string& step, std::vector<std::string> args) {
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  args.insert(args.begin(), self);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cerr << "demo: " << step << "\n";
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("demo: cannot start " + step);
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("demo: step '" + step + "' failed");
  }
}

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string Outcome(const nlohmann::json& r) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  if (r["success"].get<bool>()) {
    s << "localized at iteration " << r["converged_iteration"].get<int>() << " ("
      << r["time_to_convergence_s"].get<double>() << " s simulated), final error "
      << r["final_error_m"].get<double>() << " m";
  } else if (r["converged"].get<bool>()) {
    s << "converged on a WRONG pose at iteration " << r["converged_iteration"].get<int>()
      << ", final error " << r["final_error_m"].get<double>() << " m";
  } else {
    s << "did not converge in " << r["iterations"].get<int>() << " updates, final error "
      << r["final_error_m"].get<double>() << " m";
  }
  return s.str();
}

void RunDemo(const std::string& out, int particles, int trial, uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::filesystem::path dir(out);
  std::filesystem::create_directories(dir);
  const std::string world = (dir / "paper.yaml").string();
  const std::string map = (dir / "paper_map").string();
  RunStep("generate the paper's world (four similar rooms)",
          {"world", "generate", "--template", "paper", "--seed", "1", "-o", world});
  RunStep("render it", {"world", "render", world, "-o", (dir / "paper.png").string()});
  // Ground-truth poses: the scan-matched grid is still a cell or two off (README, status).
  RunStep("build the semantic grid map (coverage tour, camera, landmarks)",
          {"map", "build", world, "--seed", "1", "--poses", "ground-truth", "-o", map});
  const std::string n = std::to_string(particles), s = std::to_string(seed),
                    t = std::to_string(trial);
  RunStep("run amcl and semantic+ from the same start, side by side",
          {"localize", "--world", world, "--map", map, "--method", "semantic+", "--compare",
           "amcl", "--particles", n, "--seed", s, "--trial", t, "--video",
           (dir / "amcl_vs_semantic+.mp4").string(), "--snapshots", (dir / "snapshots").string(),
           "--at", "0,10,20,40", "--report", (dir / "semantic+.json").string()});
  RunStep("the amcl trial's report",
          {"localize", "--world", world, "--map", map, "--method", "amcl", "--particles", n,
           "--seed", s, "--trial", t, "--report", (dir / "amcl.json").string()});
  std::filesystem::copy_file(std::filesystem::path(map) / "semantic_map.png",
                             dir / "semantic_map.png",
                             std::filesystem::copy_options::overwrite_existing);
  const nlohmann::json amcl = ReadJson(dir / "amcl.json");
  const nlohmann::json plus = ReadJson(dir / "semantic+.json");
  const nlohmann::json mapr = ReadJson(std::filesystem::path(map) / "report.json");
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream md;
  md.setf(std::ios::fixed);
  md.precision(2);
  md << "# semloc demo\n\n"
     << "The `paper` world: four offices that look alike to a 3.5 m lidar (`paper.png`). The "
        "robot built a semantic grid map on a coverage tour: "
     << mapr["landmarks"]["count"].get<int>() << " landmarks, recall "
     << mapr["landmarks"]["recall"].get<double>() << ", median centroid error "
     << mapr["landmarks"]["median_centroid_error_m"].get<double>() << " m, occupied-cell F1 "
     << mapr["grid"]["occupied_f1"].get<double>() << " (`semantic_map.png`).\n\n"
     << "Then it woke up at an unknown pose (trial " << trial << " of seed " << seed
     << ") and wandered; both filters got the same readings, with " << particles
     << " particles:\n\n"
     << "- **amcl** (uniform start, nav2 defaults): " << Outcome(amcl) << ".\n"
     << "- **semantic+** (landmark rings, semantic measurement model): " << Outcome(plus)
     << ".\n\n"
     << "Watch `amcl_vs_semantic+.mp4` (amcl left, semantic+ right) or the snapshots at "
        "iterations 0, 10, 20 and 40 in `snapshots/`. One trial is an anecdote: "
        "`semloc experiment` measures the rates (README, Experiments).\n\n"
     << "Reproduce: `semloc localize --world " << world << " --map " << map
     << " --method semantic+ --compare amcl --particles " << n << " --seed " << s
     << " --trial " << t << " --video V.mp4 --report R.json`. Demo wall time " << wall
     << " s.\n";
  WriteFileAtomically((dir / "report.md").string(), md.str());
  std::cout << md.str();
}

}  // namespace

void AddDemoCommands(CLI::App& app) {
  auto* demo = app.add_subcommand("demo", "The whole idea in one command: world, semantic map, "
                                          "amcl vs semantic+ video and report");
  static std::string out = "out/demo";
  static int particles = 2000, trial = 0;
  static uint64_t seed = 1;
  demo->add_option("-o,--out", out, "Output directory")->capture_default_str();
  demo->add_option("--particles", particles, "Particles for both methods")->capture_default_str();
  demo->add_option("--trial", trial, "Trial index (start pose)")->capture_default_str();
  demo->add_option("--seed", seed, "Seed")->capture_default_str();
  demo->callback([] {
    if (particles < 1) throw InputError("command line", 0, "--particles", "must be positive");
    if (trial < 0) throw InputError("command line", 0, "--trial", "must be >= 0");
    RunDemo(out, particles, trial, seed);
  });
}

}  // namespace semloc::cli
