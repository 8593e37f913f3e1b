#include "model/checkpoint.h"

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace stowsim::model {
namespace {

constexpr char kMagic[] = "stowsim-vulcanvoxel-checkpoint";

uint64_t Fnv1a64(const std::string& a, uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : a) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string Hex(uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

std::string MetaText(const CheckpointMeta& m) {
  std::ostringstream out;
  out.precision(17);
  out << "epochs_done=" << m.epochs_done << "\nseed=" << m.seed << "\nbatch=" << m.batch
      << "\nlr=" << m.lr << "\nval_fraction=" << m.val_fraction << "\n";
  for (const EpochStats& e : m.history) {
    out << "epoch=" << e.epoch << " " << e.train_loss << " " << e.val_loss << " "
        << e.val_blade_dice << " " << e.val_blade_iou << " " << e.samples_per_s << "\n";
  }
  return out.str();
}

CheckpointMeta ParseMeta(const std::string& path, const std::string& text) {
  CheckpointMeta m;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const size_t eq = line.find('=');
    if (eq == std::string::npos) ThrowInputError(path, "meta", line, "must be key=value lines");
    const std::string key = line.substr(0, eq);
    std::istringstream value(line.substr(eq + 1));
    bool ok = true;
    if (key == "epochs_done") ok = static_cast<bool>(value >> m.epochs_done);
    else if (key == "seed") ok = static_cast<bool>(value >> m.seed);
    else if (key == "batch") ok = static_cast<bool>(value >> m.batch);
    else if (key == "lr") ok = static_cast<bool>(value >> m.lr);
    else if (key == "val_fraction") ok = static_cast<bool>(value >> m.val_fraction);
    else if (key == "epoch") {
      EpochStats e;
      ok = static_cast<bool>(value >> e.epoch >> e.train_loss >> e.val_loss >> e.val_blade_dice >>
                             e.val_blade_iou >> e.samples_per_s);
      m.history.push_back(e);
    }
    if (!ok) ThrowInputError(path, "meta." + key, line.substr(eq + 1), "must be a number");
  }
  return m;
}

}  // namespace

void SaveCheckpoint(const std::string& path, VulcanVoxel& net, const torch::optim::Adam* optimizer,
                    const CheckpointMeta& meta) {
  const std::string meta_blob = MetaText(meta);
  std::ostringstream model_out, optim_out;
  {
    torch::serialize::OutputArchive archive;
    net->save(archive);
    archive.save_to(model_out);
  }
  if (optimizer) {
    torch::serialize::OutputArchive archive;
    optimizer->save(archive);
    archive.save_to(optim_out);
  }
  const std::string model_blob = model_out.str(), optim_blob = optim_out.str();
  const uint64_t sum = Fnv1a64(optim_blob, Fnv1a64(model_blob, Fnv1a64(meta_blob)));
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << kMagic << "\nformat_version=" << kCheckpointFormatVersion
        << "\narchitecture=" << VulcanVoxelImpl::Descriptor() << "\nsizes=" << meta_blob.size()
        << " " << model_blob.size() << " " << optim_blob.size() << "\n";
    out << meta_blob << model_blob << optim_blob << "fnv1a64=" << Hex(sum) << "\n";
    out.close();
    if (!out) throw std::runtime_error("cannot write checkpoint " + tmp);
  });
}

CheckpointMeta LoadCheckpoint(const std::string& path, VulcanVoxel& net,
                              torch::optim::Adam* optimizer) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, "file", "(unreadable)", "must be a VulcanVoxel checkpoint file");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream head(data);
  std::string magic, version, arch, sizes;
  std::getline(head, magic);
  if (magic != kMagic) {
    ThrowInputError(path, "header", "\"" + magic.substr(0, 40) + "\"",
                    "not a VulcanVoxel checkpoint (must start with \"" + std::string(kMagic) + "\")");
  }
  std::getline(head, version);
  const std::string want_version = "format_version=" + std::to_string(kCheckpointFormatVersion);
  if (version != want_version) {
    ThrowInputError(path, "format_version", version.substr(version.find('=') + 1),
                    "this stowsim reads checkpoint format " +
                        std::to_string(kCheckpointFormatVersion));
  }
  std::getline(head, arch);
  const std::string want_arch = "architecture=" + VulcanVoxelImpl::Descriptor();
  if (arch != want_arch) {
    ThrowInputError(path, "architecture", "\"" + arch.substr(arch.find('=') + 1) + "\"",
                    "another network architecture; this stowsim builds \"" +
                        VulcanVoxelImpl::Descriptor() + "\"");
  }
  std::getline(head, sizes);
  size_t n_meta = 0, n_model = 0, n_optim = 0;
  if (std::sscanf(sizes.c_str(), "sizes=%zu %zu %zu", &n_meta, &n_model, &n_optim) != 3) {
    ThrowInputError(path, "sizes", sizes, "must be \"sizes=<meta> <model> <optimizer>\"");
  }
  const size_t start = static_cast<size_t>(head.tellg());
  const size_t need = start + n_meta + n_model + n_optim + 8 + 16 + 1;
  if (data.size() != need) {
    ThrowInputError(path, "size", std::to_string(data.size()) + " bytes",
                    "the header declares " + std::to_string(need) +
                        " bytes: the checkpoint is truncated or damaged");
  }
  const std::string meta_blob = data.substr(start, n_meta);
  const std::string model_blob = data.substr(start + n_meta, n_model);
  const std::string optim_blob = data.substr(start + n_meta + n_model, n_optim);
  const std::string trailer = data.substr(start + n_meta + n_model + n_optim);
  const uint64_t sum = Fnv1a64(optim_blob, Fnv1a64(model_blob, Fnv1a64(meta_blob)));
  if (trailer != "fnv1a64=" + Hex(sum) + "\n") {
    ThrowInputError(path, "fnv1a64", trailer.substr(8, 16),
                    "does not match the contents (" + Hex(sum) + "): the checkpoint is damaged");
  }
  CheckpointMeta meta = ParseMeta(path, meta_blob);
  try {
    std::istringstream model_in(model_blob);
    torch::serialize::InputArchive archive;
    archive.load_from(model_in);
    net->load(archive);
    if (optimizer && !optim_blob.empty()) {
      std::istringstream optim_in(optim_blob);
      torch::serialize::InputArchive optim_archive;
      optim_archive.load_from(optim_in);
      optimizer->load(optim_archive);
    }
  } catch (const c10::Error& e) {
    std::string what = e.what_without_backtrace();
    what = what.substr(0, what.find('\n'));
    ThrowInputError(path, "weights", "(unloadable)", "libtorch says: " + what);
  }
  return meta;
}

}  // namespace stowsim::model
