// apps/odraz/cli.cpp: see cli.h.
#include "cli.h"

#include <cerrno>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace odraz::cli {

namespace {

const char* kExitCodes = "Exit codes: 0 success, 1 runtime failure, 2 bad input or usage.\n";

// "--name=value" -> "--name".
std::string option_name(const std::string& arg) { return arg.substr(0, arg.find('=')); }

// A word that reads as a number ("-5", "-0.5", "1e3"): a value, not an option.
bool is_number(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

bool is_option(const std::string& s) { return s.size() > 1 && s[0] == '-' && !is_number(s); }

std::atomic<bool> g_stop{false};
extern "C" void odraz_cli_on_stop_signal(int) { g_stop.store(true); }
const int kStopSignals[3] = {SIGINT, SIGTERM, SIGHUP};

}  // namespace

StopSignals::StopSignals() {
  g_stop.store(false);
  for (int i = 0; i < 3; ++i) {
    previous_[i] = std::signal(kStopSignals[i], odraz_cli_on_stop_signal);
    // Guard: a signal the parent set to be ignored (nohup: SIGHUP) stays ignored.
    if (previous_[i] == SIG_IGN) std::signal(kStopSignals[i], SIG_IGN);
  }
}
StopSignals::~StopSignals() {
  for (int i = 0; i < 3; ++i) std::signal(kStopSignals[i], previous_[i]);
}
std::atomic<bool>* StopSignals::flag() { return &g_stop; }

// The help: the usage line, the description, then each argument and option
// with its kind, range and default, then the footer and the exit codes.
class Command::Formatter : public CLI::Formatter {
 public:
  explicit Formatter(const Command* c) : c_(c) {
    column_width(32);
    label("Positionals", "Arguments");
  }
  std::string make_help(const CLI::App* app, std::string, CLI::AppFormatMode mode) const override {
    std::string out = "usage: " + c_->usage_ + "\n\n";
    out += app->get_description();
    out += make_positionals(app);
    out += make_groups(app, mode);
    out += "\n" + app->get_footer();
    return out;
  }
  std::string make_option_opts(const CLI::Option* o) const override {
    const auto it = c_->help_.find(o);
    return it == c_->help_.end() || it->second.kind.empty() ? std::string() : " " + it->second.kind;
  }
  std::string make_option_desc(const CLI::Option* o) const override {
    std::string d = o->get_description();
    const auto it = c_->help_.find(o);
    if (it == c_->help_.end()) return d;
    const Help& h = it->second;
    std::string note = h.range;
    if (!h.fallback.empty()) note += (note.empty() ? "" : "; ") + std::string("default ") + h.fallback;
    if (!note.empty()) d += (d.find('\n') == std::string::npos && d.size() + note.size() < 50 ? " [" : "\n[") + note + "]";
    return d;
  }

 private:
  const Command* c_;
};

Command::Command(std::string usage, std::string description, std::string footer)
    : app_(std::move(description)), usage_(std::move(usage)) {
  app_.footer(footer + (footer.empty() || footer.back() == '\n' ? "" : "\n") + kExitCodes);
  app_.formatter(std::make_shared<Formatter>(this));
  app_.set_help_flag("-h,--help", "print this help and exit");
  // Guard: an option given twice is refused (CLI11 would keep the last).
  app_.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::Throw);
  app_.allow_extras();  // unknown options are reported by parse(), in the project's words
}

CLI::Option* Command::annotate(CLI::Option* o, const std::string& kind, const std::string& range,
                               const std::string& fallback) {
  help_[o] = {kind, range, fallback};
  return o;
}

CLI::Option* Command::integer(const std::string& names, int* value, int64_t lo, int64_t hi, const std::string& help,
                              const std::string& default_text) {
  CLI::Option* o = app_.add_option(names, *value, help);
  o->check(CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        errno = 0;
        char* end = nullptr;
        const long long x = std::strtoll(s.c_str(), &end, 10);
        if (errno != 0 || end == s.c_str() || *end != '\0' || x < lo || x > hi)
          return "expects a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got '" + s +
                 "'";
        return {};
      },
      ""));
  return annotate(o, "N", std::to_string(lo) + ".." + std::to_string(hi), default_text);
}

CLI::Option* Command::setting(const std::string& names, int* value, const render::SettingLimit& limit,
                              const std::string& help, const std::string& default_text) {
  return integer(names, value, limit.min, limit.max, help,
                 default_text.empty() ? std::to_string(limit.initial) : default_text);
}

CLI::Option* Command::number(const std::string& names, double* value, const std::string& kind,
                             const std::string& range_text,
                             std::function<bool(double)> ok, const std::string& help,
                             const std::string& default_text) {
  CLI::Option* o = app_.add_option(names, *value, help);
  o->check(CLI::Validator(
      [ok, range_text](std::string& s) -> std::string {
        errno = 0;
        char* end = nullptr;
        const double x = std::strtod(s.c_str(), &end);
        if (errno != 0 || end == s.c_str() || *end != '\0' || !std::isfinite(x) || !ok(x))
          return "expects a finite number" + (range_text.empty() ? "" : " " + range_text) + ", got '" + s + "'";
        return {};
      },
      ""));
  return annotate(o, kind, range_text, default_text);
}

CLI::Option* Command::text(const std::string& names, std::string* value, const std::string& kind,
                           const std::string& help, const std::string& default_text) {
  return annotate(app_.add_option(names, *value, help), kind, "", default_text);
}

CLI::Option* Command::flag(const std::string& names, bool* value, const std::string& help) {
  return app_.add_flag(names, *value, help);
}

CLI::Option* Command::positional(const std::string& name, std::string* value, const std::string& help,
                                 bool required) {
  CLI::Option* o = app_.add_option(name, *value, help);
  if (required) o->required();
  return o;
}

void Command::check_repeats() const {
  for (const CLI::Option* o : app_.get_options())
    if (o->count() > 1 && !o->get_positional())
      throw UsageError{"option " + o->get_name() + " given " + std::to_string(o->count()) + " times (give it once)"};
}

CLI::Option* Command::positionals(const std::string& name, std::vector<std::string>* values,
                                  const std::string& help) {
  return app_.add_option(name, *values, help);
}

bool Command::parse(int argc, char** argv, const std::string& too_many) {
  std::vector<std::string> args;
  for (int i = argc - 1; i >= 2; --i) args.emplace_back(argv[i]);  // CLI11 takes them reversed
  try {
    app_.parse(args);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app_.help().c_str(), stdout);
    return false;
  } catch (const CLI::RequiredError&) {
    throw UsageError{too_many.empty() ? "missing arguments" : too_many};
  } catch (const CLI::ArgumentMismatch& e) {
    check_repeats();
    const std::string what = e.what();
    throw UsageError{"option " + what.substr(0, what.find(':')) + " needs a value"};
  } catch (const CLI::ParseError& e) {
    throw UsageError{e.what()};
  }
  check_repeats();
  // What CLI11 did not take: unknown options (or, for bsdf, lobe
  // parameters) and positional arguments beyond those declared.
  const std::vector<std::string> rest = app_.remaining();
  if (!lobe_params_) {
    for (const std::string& r : rest)
      if (is_option(r)) throw UsageError{"unknown option " + option_name(r)};
    if (!rest.empty()) throw UsageError{too_many + " (got '" + rest.front() + "' too)"};
    return true;
  }
  // --NAME VALUE, --NAME=VALUE, or --NAME alone (followed by an option or
  // the end): "true".
  for (size_t i = 0; i < rest.size(); ++i) {
    const std::string& r = rest[i];
    if (!is_option(r)) {
      words_.push_back(r);
      continue;
    }
    if (r.rfind("--", 0) != 0 || r.size() < 3) throw UsageError{"unknown option " + option_name(r)};
    const std::string name = option_name(r).substr(2);
    std::string value = "true";
    if (r.find('=') != std::string::npos) value = r.substr(r.find('=') + 1);
    else if (i + 1 < rest.size() && !is_option(rest[i + 1])) value = rest[++i];
    for (const auto& [k, v] : params_)
      if (k == name) throw UsageError{"option --" + name + " given twice (give it once)"};
    params_.emplace_back(name, value);
  }
  return true;
}

}  // namespace odraz::cli
