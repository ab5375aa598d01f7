// apps/odraz/main.cpp: `odraz <command> [options]`.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "cli.h"
#include "commands.h"
#include "common/error.h"

namespace {

const char* kUsage =
    "odraz " ODRAZ_VERSION ": physically based BRDF lobes and a path tracer for glTF 2.0\n"
    "\n"
    "usage: odraz <command> [options]   (odraz <command> --help for each)\n"
    "\n"
    "commands:\n"
    "  render [SCENE]    render a glTF scene to OpenEXR (default scenes/cornell-box.gltf)\n"
    "  info SCENE        what a scene holds: meshes, lights, materials and their lobes, cameras\n"
    "  bsdf LOBE         directional albedo of a lobe; --check runs the physical checks,\n"
    "                    --plot FILE draws its goniometric diagram\n"
    "  fit DATA          fit an analytic model to measured BRDF data (--model ...);\n"
    "                    --study OUT fits every model to every shared-asset material\n"
    "  study SCENE       what accuracy costs in time: error vs time of the renderer's knobs\n"
    "  merge OUT IN...   merge renders of disjoint samples (--sample-offset) into one EXR\n"
    "\n"
    "exit codes: 0 success, 1 runtime failure, 2 bad input or usage\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? odraz::kExitInput : odraz::kExitOk;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::puts("odraz " ODRAZ_VERSION);
    return 0;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "render") return odraz::cli::cmd_render(argc, argv);
    if (cmd == "info") return odraz::cli::cmd_info(argc, argv);
    if (cmd == "bsdf") return odraz::cli::cmd_bsdf(argc, argv);
    if (cmd == "fit") return odraz::cli::cmd_fit(argc, argv);
    if (cmd == "study") return odraz::cli::cmd_study(argc, argv);
    if (cmd == "merge") return odraz::cli::cmd_merge(argc, argv);
    std::fprintf(stderr, "odraz: unknown command '%s' (try odraz --help)\n", cmd.c_str());
    return odraz::kExitInput;
  } catch (const odraz::cli::UsageError& e) {
    std::fprintf(stderr, "odraz %s: %s (try odraz %s --help)\n", cmd.c_str(), e.message.c_str(), cmd.c_str());
    return odraz::kExitInput;
  } catch (const odraz::InputError& e) {
    std::fprintf(stderr, "odraz %s: error: %s\n", cmd.c_str(), e.what());
    return odraz::kExitInput;
  } catch (const odraz::RuntimeError& e) {
    std::fprintf(stderr, "odraz %s: error: %s\n", cmd.c_str(), e.what());
    return odraz::kExitRuntime;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "odraz %s: error: out of memory\n", cmd.c_str());
    return odraz::kExitRuntime;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "odraz %s: error: %s\n", cmd.c_str(), e.what());
    return odraz::kExitRuntime;
  }
}
