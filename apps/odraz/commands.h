// apps/odraz/commands.h: the subcommands of the odraz command line.
// Each returns the process exit code: 0 success, 1 runtime failure, 2 bad
// input or usage (common/error.h).
#pragma once

namespace odraz::cli {

int cmd_render(int argc, char** argv);
int cmd_info(int argc, char** argv);
int cmd_bsdf(int argc, char** argv);
int cmd_fit(int argc, char** argv);
int cmd_study(int argc, char** argv);
int cmd_merge(int argc, char** argv);

}  // namespace odraz::cli
