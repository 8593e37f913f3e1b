// `stowsim export-coco`: a dataset's views and item masks as COCO instance
// annotations (docs/dataset.md, "COCO export").
#include <cstdio>
#include <memory>
#include <string>

#include "apps/commands.h"
#include "io/coco.h"

namespace stowsim::apps {

Command AddExportCocoCommand(CLI::App& root) {
  struct Options {
    std::string data, out;
    bool quiet = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = root.add_subcommand(
      "export-coco",
      "Write a dataset's views as COCO instance annotations (docs/dataset.md, COCO export):\n"
      "OUT/images/<shard>-<episode>.png (the RGB views) and then OUT/instances.json, one\n"
      "annotation per item visible in a view: its shape's category (a fixed table), bbox,\n"
      "area and visible mask as compressed RLE, as pycocotools writes it. Each file is written\n"
      "atomically; a rerun gives the same bytes.");
  cmd->add_option("--data", opt->data, "dataset directory")->required();
  cmd->add_option("--out", opt->out, "output folder (created if missing)")->required();
  cmd->add_flag("--quiet", opt->quiet, "no progress bar");
  return {cmd, [opt] {
            io::CocoExportOptions o;
            o.data_dir = opt->data;
            o.out_dir = opt->out;
            o.command = "stowsim export-coco --data " + opt->data + " --out " + opt->out;
            o.progress = !opt->quiet;
            const io::CocoExportSummary s = io::ExportCoco(o);
            std::printf("%s: %zu images, %zu annotations\n", s.json_path.c_str(), s.images,
                        s.annotations);
            return 0;
          }};
}

}  // namespace stowsim::apps
