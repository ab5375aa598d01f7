// apps/odraz/cmd_merge.cpp: `odraz merge OUT.exr IN1.exr IN2.exr ...`.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "common/error.h"
#include "image/image_io.h"
#include "render/merge.h"

namespace odraz::cli {

int cmd_merge(int argc, char** argv) {
  std::string out_path;
  std::vector<std::string> in_paths;
  bool quiet = false;
  Command c("odraz merge OUT.exr IN1.exr IN2.exr [...]",
            "Merges renders of one scene with the same settings and disjoint samples (odraz render\n"
            "--sample-offset K --spp N, or other seeds) into the EXR one render of all their samples\n"
            "writes: pixels, error estimate and attributes, weighted by the sample counts. Refuses\n"
            "other scenes, sizes or settings and overlapping sample ranges, naming the file and the\n"
            "attribute (docs/distributed.md).\n",
            "");
  c.positional("OUT", &out_path, "the merged OpenEXR file to write", true);
  c.positionals("IN", &in_paths, "two or more EXRs of odraz render (float, not --half)");
  c.flag("-q,--quiet", &quiet, "errors only: no summary line");
  if (!c.parse(argc, argv, "expects OUT.exr and two or more input files")) return 0;
  if (in_paths.size() < 2) throw UsageError{"expects OUT.exr and two or more input files"};
  if (std::filesystem::path(out_path).extension() != ".exr")
    throw UsageError{"the output must be an .exr file, got '" + out_path + "'"};
  std::error_code ec;
  for (const std::string& p : in_paths)
    if (std::filesystem::equivalent(p, out_path, ec))
      throw InputError(out_path + ": the output would overwrite the input " + p);

  std::vector<render::MergeInput> inputs;
  for (const std::string& p : in_paths) {
    render::MergeInput in;
    in.path = p;
    in.image = image::read_image(p, &in.attrs);
    inputs.push_back(std::move(in));
  }
  const render::Merged merged = render::merge_renders(inputs);
  image::write_exr(out_path, merged.image, merged.attrs);
  if (!quiet) {
    auto attr = [&](const char* k) { return std::get<std::string>(merged.attrs.at(k)); };
    std::fprintf(stderr, "odraz merge: wrote %s: %zu files, %d spp (samples %s); estimated relative RMSE %.3g\n",
                 out_path.c_str(), inputs.size(), std::get<int>(merged.attrs.at("odraz:spp")),
                 attr("odraz:sampleRanges").c_str(), double(std::get<float>(merged.attrs.at("odraz:relativeRmseEstimate"))));
  }
  return 0;
}

}  // namespace odraz::cli
