// apps/odraz/cli.h: the command line of one `odraz` subcommand, on CLI11.
//
// Each option is declared once, with its range and default; --help lists
// every option with them (and the exit codes), parsing checks them. Usage
// errors throw UsageError, one sentence naming the option (main.cpp prints it,
// exit 2):
//   - an unknown option:                  "unknown option --bogus"
//   - an option given twice:              "option --spp given 2 times (give it once)"
//   - an option without its value:        "option --spp needs a value"
//   - a value outside the range:          "--spp: expects a whole number from 1 to 16777216, got '0'"
// Lobe parameters of `odraz bsdf` are dynamic (the lobe decides which it
// reads): with lobe_params(), options the command does not declare are
// collected as --NAME VALUE pairs instead of refused; a NAME followed by
// another option or by the end has the value "true" (a boolean parameter).
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "render/renderer.h"

namespace odraz::cli {

struct UsageError {
  std::string message;
};

// SIGINT (Ctrl-C), SIGTERM (kill, a batch system's stop) and SIGHUP (the
// terminal closed) while one lives: each sets stop_requested() (render()'s
// stop flag: the render ends after its pass) instead of killing the process.
// A signal that was ignored (nohup's SIGHUP) stays ignored. Restores the
// previous handlers when it ends.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  static std::atomic<bool>* flag();

 private:
  void (*previous_[3])(int);
};

class Command {
 public:
  // usage: the synopsis ("odraz render [SCENE] [options]"); description: the
  // paragraph under it; footer: notes after the options (the exit codes are
  // appended to every command's).
  Command(std::string usage, std::string description, std::string footer);
  Command(const Command&) = delete;
  Command& operator=(const Command&) = delete;

  // A whole number within [lo, hi].
  CLI::Option* integer(const std::string& names, int* value, int64_t lo, int64_t hi, const std::string& help,
                       const std::string& default_text);
  // A render setting: the range and default of render/renderer.h's table
  // (default_text: when the command's default differs, e.g. derived).
  CLI::Option* setting(const std::string& names, int* value, const render::SettingLimit& limit,
                       const std::string& help, const std::string& default_text = "");
  // A finite number for which ok(x) holds; range_text says which ("> 0").
  // kind: what it is in the help ("SECONDS").
  CLI::Option* number(const std::string& names, double* value, const std::string& kind, const std::string& range_text,
                      std::function<bool(double)> ok, const std::string& help, const std::string& default_text);
  // Text; kind: what it is in the help ("FILE", "path|direct|...").
  CLI::Option* text(const std::string& names, std::string* value, const std::string& kind, const std::string& help,
                    const std::string& default_text);
  CLI::Option* flag(const std::string& names, bool* value, const std::string& help);
  // A positional argument; optional unless required.
  CLI::Option* positional(const std::string& name, std::string* value, const std::string& help, bool required);
  // All the positional arguments after those declared before it.
  CLI::Option* positionals(const std::string& name, std::vector<std::string>* values, const std::string& help);

  // Collect undeclared options as lobe parameters (odraz bsdf).
  void lobe_params() { lobe_params_ = true; }

  // Parses argv[2..] (argv[1] is the command). Returns false when --help was
  // asked for and printed (the command then exits 0). Throws UsageError.
  // too_many: the message for a positional argument beyond those declared.
  bool parse(int argc, char** argv, const std::string& too_many);

  bool given(const CLI::Option* o) const { return o->count() > 0; }
  // With lobe_params(): the --NAME VALUE pairs in the order given, and the
  // words that were no parameter's value (the lobe name).
  const std::vector<std::pair<std::string, std::string>>& params() const { return params_; }
  const std::vector<std::string>& words() const { return words_; }

 private:
  struct Help {
    std::string kind, range, fallback;
  };
  class Formatter;
  CLI::Option* annotate(CLI::Option* o, const std::string& kind, const std::string& range,
                        const std::string& fallback);
  void check_repeats() const;

  CLI::App app_;
  std::string usage_;
  std::map<const CLI::Option*, Help> help_;
  bool lobe_params_ = false;
  std::vector<std::pair<std::string, std::string>> params_;
  std::vector<std::string> words_;
};

}  // namespace odraz::cli
