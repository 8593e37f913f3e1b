#include "model/checkpoint.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "io/framing/checksum_trailer.h"
#include "model/internal/checkpoint_archive.h"

namespace stowsim::model {
namespace {

constexpr char kFormat[] = "stowsim-vulcanvoxel-checkpoint";
constexpr char kZipMagic[] = "PK\x03\x04";

[[noreturn]] void RefuseUnreadable(const std::string& path, const char* field, const char* value,
                                   std::string what) {
  what = what.substr(0, what.find('\n'));
  ThrowInputError(
      path, field, value,
      what.empty() ? "libtorch cannot read it: the archive is damaged" : "libtorch says: " + what);
}

/// Runs `read`; what libtorch throws at a damaged archive (c10::Error, and
/// torch::jit::ErrorReport from its unpickler, which is no c10::Error) becomes
/// the InputError "<path>: <field> = <value>, libtorch says: <first line>".
template <typename Read>
decltype(auto) ReadingLibtorch(const std::string& path, const char* field, const char* value,
                               Read&& read) {
  try {
    return read();
  } catch (const InputError&) {
    throw;
  } catch (const c10::Error& e) {
    RefuseUnreadable(path, field, value, e.what_without_backtrace());
  } catch (const std::exception& e) {
    RefuseUnreadable(path, field, value, e.what());
  }
}

/// Typed reads of the archive's IValues; a missing or mistyped one is an InputError.
class MetaReader {
 public:
  MetaReader(const std::string& path, torch::serialize::InputArchive* archive)
      : path_(path), archive_(archive) {}

  c10::IValue Get(const std::string& key) const {
    c10::IValue v;
    if (!archive_->try_read(key, v)) {
      ThrowInputError(path_, key, "(missing)", "a format-2 checkpoint stores it");
    }
    return v;
  }
  int64_t Int(const std::string& key) const {
    const c10::IValue v = Get(key);
    if (!v.isInt()) Mistyped(key, v, "an integer");
    return v.toInt();
  }
  double Double(const std::string& key) const {
    const c10::IValue v = Get(key);
    if (!v.isDouble()) Mistyped(key, v, "a float");
    return v.toDouble();
  }
  std::string String(const std::string& key) const {
    const c10::IValue v = Get(key);
    if (!v.isString()) Mistyped(key, v, "a string");
    return v.toStringRef();
  }
  std::vector<int64_t> IntList(const std::string& key) const {
    const c10::IValue v = Get(key);
    if (!v.isIntList()) Mistyped(key, v, "a list of integers");
    return v.toIntVector();
  }
  /// The optional fields (TrainingData, weights_only): absent reads as
  /// `absent`, present must have the type.
  std::string OptionalString(const std::string& key) const {
    c10::IValue v;
    if (!archive_->try_read(key, v)) return "";
    if (!v.isString()) Mistyped(key, v, "a string");
    return v.toStringRef();
  }
  std::vector<int64_t> OptionalIntList(const std::string& key) const {
    c10::IValue v;
    if (!archive_->try_read(key, v)) return {};
    if (!v.isIntList()) Mistyped(key, v, "a list of integers");
    return v.toIntVector();
  }
  bool OptionalBool(const std::string& key) const {
    c10::IValue v;
    if (!archive_->try_read(key, v)) return false;
    if (!v.isBool()) Mistyped(key, v, "a boolean");
    return v.toBool();
  }
  int64_t OptionalInt(const std::string& key, int64_t absent) const {
    c10::IValue v;
    if (!archive_->try_read(key, v)) return absent;
    if (!v.isInt()) Mistyped(key, v, "an integer");
    return v.toInt();
  }
  double OptionalDouble(const std::string& key, double absent) const {
    c10::IValue v;
    if (!archive_->try_read(key, v)) return absent;
    if (!v.isDouble()) Mistyped(key, v, "a float");
    return v.toDouble();
  }
  /// A per-epoch list; absent reads as `size` copies of `absent`.
  std::vector<double> OptionalDoubleList(const std::string& key, size_t size, double absent) const {
    c10::IValue v;
    if (!archive_->try_read(key, v)) return std::vector<double>(size, absent);
    return DoubleList(key, size);
  }
  std::vector<double> DoubleList(const std::string& key, size_t size) const {
    const c10::IValue v = Get(key);
    if (!v.isDoubleList()) Mistyped(key, v, "a list of floats");
    std::vector<double> list = v.toDoubleVector();
    if (list.size() != size) {
      ThrowInputError(path_, key, std::to_string(list.size()) + " entries",
                      "must have one per epoch of history_epoch (" + std::to_string(size) + ")");
    }
    return list;
  }

 private:
  [[noreturn]] void Mistyped(const std::string& key, const c10::IValue& v,
                             const std::string& want) const {
    ThrowInputError(path_, key, "(a " + std::string(v.tagKind()) + ")", "must be " + want);
  }

  const std::string& path_;
  torch::serialize::InputArchive* archive_;
};

/// Refuses a format-1 file (text header, FNV-1a trailer) with one line that
/// says what it is and what to do. Format 1 only existed in 0.1.0 development
/// builds; reading it would mean keeping the hand-written parser that format 2
/// replaces, for files that a rerun of `stowsim train` (or that older build)
/// handles.
void RefuseFormat1(const std::string& path, const std::string& data) {
  std::istringstream head(data);
  std::string magic, version = "1";
  std::getline(head, magic);
  std::string line;
  if (std::getline(head, line) && line.rfind("format_version=", 0) == 0) {
    version = line.substr(line.find('=') + 1, 8);
  }
  ThrowInputError(path, "format_version", version,
                  "this is the pre-" + std::to_string(kCheckpointFormatVersion) +
                      " checkpoint format (text header), which this stowsim no longer reads; "
                      "retrain with `stowsim train`, or use a stowsim from before checkpoint "
                      "format " +
                      std::to_string(kCheckpointFormatVersion));
}

}  // namespace

namespace internal {

std::string CheckpointArchive(torch::nn::Module& net, const torch::optim::Adam* optimizer,
                              const CheckpointMeta& meta, const std::string& architecture,
                              int64_t format_version) {
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(kFormat)));
  archive.write("format_version", c10::IValue(format_version));
  archive.write("architecture", c10::IValue(architecture));
  archive.write("epochs_done", c10::IValue(static_cast<int64_t>(meta.epochs_done)));
  archive.write("seed", c10::IValue(static_cast<int64_t>(meta.seed)));
  archive.write("batch", c10::IValue(static_cast<int64_t>(meta.batch)));
  archive.write("lr", c10::IValue(meta.lr));
  archive.write("val_fraction", c10::IValue(meta.val_fraction));
  std::vector<int64_t> epoch;
  std::vector<double> train_loss, val_loss, dice, iou, rate, lr;
  for (const EpochStats& e : meta.history) {
    lr.push_back(e.lr);
    epoch.push_back(e.epoch);
    train_loss.push_back(e.train_loss);
    val_loss.push_back(e.val_loss);
    dice.push_back(e.val_blade_dice);
    iou.push_back(e.val_blade_iou);
    rate.push_back(e.samples_per_s);
  }
  archive.write("history_epoch", c10::IValue(epoch));
  archive.write("history_train_loss", c10::IValue(train_loss));
  archive.write("history_val_loss", c10::IValue(val_loss));
  archive.write("history_val_blade_dice", c10::IValue(dice));
  archive.write("history_val_blade_iou", c10::IValue(iou));
  archive.write("history_samples_per_s", c10::IValue(rate));
  archive.write("history_lr", c10::IValue(lr));
  archive.write("schedule", c10::IValue(meta.schedule));
  archive.write("patience", c10::IValue(static_cast<int64_t>(meta.patience)));
  archive.write("lr_patience", c10::IValue(static_cast<int64_t>(meta.lr_patience)));
  archive.write("lr_factor", c10::IValue(meta.lr_factor));
  archive.write("min_lr_fraction", c10::IValue(meta.min_lr_fraction));
  archive.write("max_epochs", c10::IValue(static_cast<int64_t>(meta.max_epochs)));
  archive.write("precision", c10::IValue(meta.precision));
  archive.write("data_versions", c10::IValue(meta.data.data_versions));
  archive.write("voxel_grid", c10::IValue(meta.data.voxel_grid));
  archive.write("voxel_channels", c10::IValue(meta.data.voxel_channels));
  archive.write("perception", c10::IValue(meta.data.perception));
  archive.write("weights_only", c10::IValue(meta.weights_only));
  torch::serialize::OutputArchive model;
  net.save(model);
  archive.write("model", model);
  if (optimizer) {
    torch::serialize::OutputArchive optim;
    optimizer->save(optim);
    archive.write("optimizer", optim);
  }
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

std::string Sealed(const std::string& archive) { return io::WithChecksumTrailer(archive); }

}  // namespace internal

void SaveCheckpoint(const std::string& path, torch::nn::Module& net,
                    const std::string& architecture, const torch::optim::Adam* optimizer,
                    const CheckpointMeta& meta) {
  const std::string data = internal::Sealed(
      internal::CheckpointArchive(net, optimizer, meta, architecture, kCheckpointFormatVersion));
  WriteBytesAtomically(path, data.data(), data.size());
}

void SaveCheckpoint(const std::string& path, VulcanVoxel& net, const torch::optim::Adam* optimizer,
                    const CheckpointMeta& meta) {
  SaveCheckpoint(path, *net, VulcanVoxelImpl::Descriptor(), optimizer, meta);
}

namespace {

/// The architecture of a loaded archive after checking its format and format
/// version.
std::string CheckedArchitecture(const std::string& path, torch::serialize::InputArchive& archive) {
  const MetaReader read(path, &archive);
  c10::IValue format;
  if (!archive.try_read("format", format) || !format.isString() ||
      format.toStringRef() != kFormat) {
    ThrowInputError(path, "format",
                    format.isString() ? "\"" + format.toStringRef() + "\"" : "(none)",
                    "not a stowsim checkpoint (must be \"" + std::string(kFormat) + "\")");
  }
  const int64_t version = read.Int("format_version");
  if (version != kCheckpointFormatVersion) {
    ThrowInputError(
        path, "format_version", std::to_string(version),
        "this stowsim reads checkpoint format " + std::to_string(kCheckpointFormatVersion));
  }
  return read.String("architecture");
}

/// Opens a checkpoint's archive after checking its header, trailer, checksum,
/// format and format version; returns its architecture descriptor.
std::string OpenArchive(const std::string& path, torch::serialize::InputArchive* archive_out) {
  torch::serialize::InputArchive& archive = *archive_out;
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, "file", "(unreadable)", "must be a stowsim checkpoint file");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (data.rfind(std::string(kFormat) + "\n", 0) == 0) RefuseFormat1(path, data);
  if (data.rfind(kZipMagic, 0) != 0) {
    const std::string first = data.substr(0, std::min(data.find('\n'), size_t{40}));
    ThrowInputError(path, "header", "\"" + first + "\"",
                    "not a stowsim checkpoint (must be a torch archive followed by an "
                    "\"xxh3-64=\" trailer)");
  }

  // The trailer, then the checksum over everything before it.
  const size_t archive_size = io::CheckedPayloadSize(data, path, "checkpoint");

  return ReadingLibtorch(path, "archive", "(unreadable)", [&] {
    archive.load_from(data.data(), archive_size);
    return CheckedArchitecture(path, archive);
  });
}

/// The training state, history and TrainingData of an opened archive.
CheckpointMeta ReadMeta(const MetaReader& read) {
  CheckpointMeta meta;
  meta.epochs_done = static_cast<int>(read.Int("epochs_done"));
  meta.seed = static_cast<uint64_t>(read.Int("seed"));
  meta.batch = static_cast<int>(read.Int("batch"));
  meta.lr = read.Double("lr");
  meta.val_fraction = read.Double("val_fraction");
  const std::vector<int64_t> epoch = read.IntList("history_epoch");
  const size_t n = epoch.size();
  const std::vector<double> train_loss = read.DoubleList("history_train_loss", n),
                            val_loss = read.DoubleList("history_val_loss", n),
                            dice = read.DoubleList("history_val_blade_dice", n),
                            iou = read.DoubleList("history_val_blade_iou", n),
                            rate = read.DoubleList("history_samples_per_s", n),
                            lr = read.OptionalDoubleList("history_lr", n, meta.lr);
  for (size_t i = 0; i < n; ++i) {
    meta.history.push_back(
        {static_cast<int>(epoch[i]), train_loss[i], val_loss[i], dice[i], iou[i], rate[i], lr[i]});
  }
  const CheckpointMeta defaults;
  meta.schedule = read.OptionalString("schedule");
  if (meta.schedule.empty()) meta.schedule = defaults.schedule;
  meta.patience = static_cast<int>(read.OptionalInt("patience", defaults.patience));
  meta.lr_patience = static_cast<int>(read.OptionalInt("lr_patience", defaults.lr_patience));
  meta.lr_factor = read.OptionalDouble("lr_factor", defaults.lr_factor);
  meta.min_lr_fraction = read.OptionalDouble("min_lr_fraction", defaults.min_lr_fraction);
  meta.max_epochs = static_cast<int>(read.OptionalInt("max_epochs", defaults.max_epochs));
  meta.precision = read.OptionalString("precision");
  if (meta.precision.empty()) meta.precision = defaults.precision;
  meta.data.data_versions = read.OptionalIntList("data_versions");
  meta.data.voxel_grid = read.OptionalString("voxel_grid");
  meta.data.voxel_channels = read.OptionalString("voxel_channels");
  meta.data.perception = read.OptionalString("perception");
  meta.weights_only = read.OptionalBool("weights_only");
  return meta;
}

}  // namespace

std::string ReadCheckpointArchitecture(const std::string& path) {
  torch::serialize::InputArchive archive;
  return OpenArchive(path, &archive);
}

CheckpointMeta LoadCheckpoint(const std::string& path, torch::nn::Module& net,
                              const std::string& architecture_wanted,
                              torch::optim::Adam* optimizer) {
  torch::serialize::InputArchive archive;
  const std::string architecture = OpenArchive(path, &archive);
  const MetaReader read(path, &archive);
  if (architecture != architecture_wanted) {
    ThrowInputError(
        path, "architecture", "\"" + architecture + "\"",
        "another network architecture; this stowsim builds \"" + architecture_wanted + "\"");
  }

  CheckpointMeta meta =
      ReadingLibtorch(path, "archive", "(unreadable)", [&] { return ReadMeta(read); });
  ReadingLibtorch(path, "weights", "(unloadable)", [&] {
    torch::serialize::InputArchive model;
    if (!archive.try_read("model", model)) {
      ThrowInputError(path, "model", "(missing)", "a format-2 checkpoint stores the weights");
    }
    net.load(model);
    torch::serialize::InputArchive optim;
    if (optimizer && archive.try_read("optimizer", optim)) optimizer->load(optim);
  });
  return meta;
}

CheckpointMeta LoadCheckpoint(const std::string& path, VulcanVoxel& net,
                              torch::optim::Adam* optimizer) {
  return LoadCheckpoint(path, *net, VulcanVoxelImpl::Descriptor(), optimizer);
}

std::string HistoryCsv(const std::vector<EpochStats>& history) {
  std::ostringstream out;
  out.precision(6);
  out << "epoch,train_loss,val_loss,val_blade_dice,val_blade_iou,lr,samples_per_s\n";
  for (const EpochStats& e : history) {
    out << e.epoch << "," << e.train_loss << "," << e.val_loss << "," << e.val_blade_dice << ","
        << e.val_blade_iou << "," << e.lr << "," << e.samples_per_s << "\n";
  }
  return out.str();
}

CheckpointMeta ReadCheckpointMeta(const std::string& path) {
  torch::serialize::InputArchive archive;
  OpenArchive(path, &archive);
  return ReadingLibtorch(path, "archive", "(unreadable)",
                         [&] { return ReadMeta(MetaReader(path, &archive)); });
}

const MethodInfo& CheckpointMethod(const std::string& path) {
  const std::string architecture = ReadCheckpointArchitecture(path);
  const MethodInfo* info = MethodOfDescriptor(architecture);
  if (!info) {
    ThrowInputError(path, "architecture", "\"" + architecture + "\"",
                    "no method of this stowsim (" + MethodChoices() + ") has this architecture");
  }
  return *info;
}

CheckpointMeta ExportWeightsOnly(const std::string& from, const std::string& to) {
  const MethodInfo& info = CheckpointMethod(from);
  const std::unique_ptr<MethodModel> model = MakeMethodModel(info.id, 0);
  const std::string architecture = model->Descriptor();
  CheckpointMeta meta = LoadCheckpoint(from, model->weights(), architecture);
  meta.weights_only = true;
  SaveCheckpoint(to, model->weights(), architecture, nullptr, meta);
  return meta;
}

}  // namespace stowsim::model
