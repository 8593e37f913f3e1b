#pragma once
/// @file A small RAII adapter over the HDF5 C API, just what the dataset shards need.
///
/// HDF5's own style (hid_t handles closed by H5*close, herr_t status codes, a
/// global error stack printed to stderr) stops here: handles are owned by Hid,
/// failures throw Hdf5Error naming the object path inside the file, and
/// Hdf5Session silences the error-stack printing while it is alive.
///
/// Everything written is deterministic: no object timestamps
/// (H5Pset_obj_track_times(…, 0) on every group and dataset), little-endian
/// file types, whole-image chunks. Numbers are written in the file types
/// H5T_STD_*LE / H5T_IEEE_F*LE and read through the native types.
///
/// The Debian serial HDF5 is not guaranteed thread-safe, so every use must hold
/// an Hdf5Session, which also serialises callers on a process-wide mutex.

#include <hdf5.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace stowsim::io::internal {

/// An HDF5 call failed, or an object has the wrong type or shape. `object` is
/// the path inside the file ("episodes/00000003/rgb", or "file" for the file).
class Hdf5Error : public std::runtime_error {
 public:
  Hdf5Error(std::string object, const std::string& what)
      : std::runtime_error(what), object_(std::move(object)) {}
  const std::string& object() const { return object_; }

 private:
  std::string object_;
};

/// Holds the process-wide HDF5 lock and turns off HDF5's automatic error-stack
/// printing (H5Eset_auto2) until destroyed, when the previous handler returns.
/// The first session of a process also tells HDF5 not to shut itself down at
/// exit (H5dont_atexit): a file whose write failed (a full disk) stays open in
/// HDF5 after its close fails, and HDF5 1.10's shutdown then crashes flushing
/// it again (SIGSEGV in H5F__close_cb), after the refusal was printed. Every
/// file stowsim opens is closed before exit, so the shutdown has nothing else
/// to do.
class Hdf5Session {
 public:
  Hdf5Session();
  ~Hdf5Session();
  Hdf5Session(const Hdf5Session&) = delete;
  Hdf5Session& operator=(const Hdf5Session&) = delete;

 private:
  std::unique_lock<std::mutex> lock_;
  H5E_auto2_t old_func_ = nullptr;
  void* old_data_ = nullptr;
};

/// Owns one HDF5 identifier and closes it with the matching H5*close.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid() = default;
  Hid(hid_t id, Closer close) : id_(id), close_(close) {}
  ~Hid() { Reset(); }
  Hid(Hid&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Hid& operator=(Hid&& other) noexcept;
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void Reset();
  /// Gives up the id without closing it: the caller closes it.
  hid_t Release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

/// The element types the adapter reads and writes.
enum class Scalar { kUint8, kInt8, kInt32, kInt64, kUint64, kFloat32, kFloat64 };

template <typename T>
struct ScalarOf;
template <>
struct ScalarOf<uint8_t> {
  static constexpr Scalar value = Scalar::kUint8;
};
template <>
struct ScalarOf<int8_t> {
  static constexpr Scalar value = Scalar::kInt8;
};
template <>
struct ScalarOf<int32_t> {
  static constexpr Scalar value = Scalar::kInt32;
};
template <>
struct ScalarOf<int64_t> {
  static constexpr Scalar value = Scalar::kInt64;
};
template <>
struct ScalarOf<uint64_t> {
  static constexpr Scalar value = Scalar::kUint64;
};
template <>
struct ScalarOf<float> {
  static constexpr Scalar value = Scalar::kFloat32;
};
template <>
struct ScalarOf<double> {
  static constexpr Scalar value = Scalar::kFloat64;
};

/// The native (memory) and little-endian (file) HDF5 type of a Scalar; not owned.
hid_t NativeType(Scalar s);
hid_t FileType(Scalar s);

/// How a dataset is laid out: contiguous, or chunked (one chunk holding the
/// whole dataset, or `chunk_rows` rows of the first dimension per chunk),
/// optionally byte-shuffled and gzip-compressed.
struct Storage {
  bool compress = false;
  int gzip_level = 4;
  bool shuffle = false;
  /// With `compress`: rows of the first dimension per chunk (the other
  /// dimensions whole), so one row reads without the rest; 0 = one chunk.
  /// WriteArray only (WriteCompound always writes one chunk).
  hsize_t chunk_rows = 0;
};

/// One member of a compound type, in memory at `offset` in a struct.
struct CompoundMember {
  const char* name;
  size_t offset;
  Scalar type;
};

/// A compound type: the memory layout of a C++ struct and the packed
/// little-endian file layout with the same member names, in the given order.
class CompoundType {
 public:
  CompoundType(size_t struct_size, const std::vector<CompoundMember>& members);
  hid_t memory() const { return memory_.get(); }
  hid_t file() const { return file_.get(); }
  /// A memory type holding only `member` (at offset 0), for reading one column.
  Hid MemberOnly(const std::string& member) const;

 private:
  std::vector<CompoundMember> members_;
  Hid memory_, file_;
};

/// A file or a group: the place datasets, groups and attributes hang from.
/// `path()` is the object's path from the root without a leading slash ("" for
/// the root), used in error messages.
class Node {
 public:
  /// Creates (truncating) a file for writing.
  static Node CreateFile(const std::string& filename);
  /// Opens an existing file read-only. Throws Hdf5Error("file", …) when it is
  /// not HDF5 or cannot be opened (e.g. truncated).
  static Node OpenFile(const std::string& filename);
  /// Writes out everything of a file CreateFile made and closes it, checked:
  /// throws Hdf5Error("file", "cannot be written …") when the disk refuses a
  /// write. A writer calls it before committing the file: HDF5 writes its
  /// metadata when the file is flushed or closed, and a close by the
  /// destructor cannot report that it failed (a full disk there left a
  /// damaged file that looked complete). Every other Node of the file must be
  /// gone first.
  void CloseFile();

  const std::string& path() const { return path_; }
  /// The path of a child: path() + "/" + name.
  std::string Child(const std::string& name) const;

  Node CreateGroup(const std::string& name) const;
  Node OpenGroup(const std::string& name) const;
  /// Whether a link `name` exists (a direct child).
  bool Has(const std::string& name) const;
  /// Names of the direct children, in increasing name order.
  std::vector<std::string> Children() const;

  // Datasets. `dims` may contain zeros (empty datasets are stored and read back).
  void WriteArray(const std::string& name, const std::vector<hsize_t>& dims, Scalar type,
                  const void* data, const Storage& storage = {}) const;
  template <typename T>
  void WriteArray(const std::string& name, const std::vector<hsize_t>& dims, const T* data,
                  const Storage& storage = {}) const {
    WriteArray(name, dims, ScalarOf<T>::value, data, storage);
  }
  template <typename T>
  void WriteScalar(const std::string& name, T value) const {
    WriteArray(name, {}, ScalarOf<T>::value, &value);
  }
  /// A scalar variable-length UTF-8 string dataset.
  void WriteString(const std::string& name, const std::string& value) const;
  /// A 1-D variable-length UTF-8 string dataset.
  void WriteStrings(const std::string& name, const std::vector<std::string>& values) const;
  /// A 1-D dataset of `count` structs of a compound type.
  void WriteCompound(const std::string& name, const CompoundType& type, size_t count,
                     const void* data, const Storage& storage = {}) const;

  /// The shape of a dataset (empty for a scalar).
  std::vector<hsize_t> Dims(const std::string& name) const;
  /// Reads a whole numeric dataset into `data` (resized), converting to `type`;
  /// throws unless the stored class (integer / float) matches. Returns the shape.
  std::vector<hsize_t> ReadArray(const std::string& name, Scalar type,
                                 std::vector<unsigned char>* bytes) const;
  template <typename T>
  std::vector<T> ReadArray(const std::string& name, std::vector<hsize_t>* dims = nullptr) const {
    std::vector<unsigned char> bytes;
    std::vector<hsize_t> shape = ReadArray(name, ScalarOf<T>::value, &bytes);
    std::vector<T> out(bytes.size() / sizeof(T));
    if (!out.empty()) std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
    if (dims) *dims = std::move(shape);
    return out;
  }
  /// Reads a dataset holding exactly one value (scalar or one element).
  template <typename T>
  T ReadScalar(const std::string& name) const {
    const std::vector<T> v = ReadArray<T>(name);
    if (v.size() != 1) ThrowShape(name, "must hold exactly one value");
    return v[0];
  }
  /// Reads a scalar string dataset (variable or fixed length).
  std::string ReadString(const std::string& name) const;
  /// Reads a 1-D string dataset (variable or fixed length).
  std::vector<std::string> ReadStrings(const std::string& name) const;
  /// Reads a 1-D compound dataset through `memory_type` into `count` structs of
  /// `struct_size` bytes. Members of `memory_type` must exist in the file.
  std::vector<unsigned char> ReadCompound(const std::string& name, hid_t memory_type,
                                          size_t struct_size, size_t* count) const;

  // Attributes of this node.
  void SetAttribute(const std::string& name, Scalar type, const void* value) const;
  template <typename T>
  void SetAttribute(const std::string& name, T value) const {
    SetAttribute(name, ScalarOf<T>::value, &value);
  }
  void SetAttribute(const std::string& name, const std::string& value) const;
  void SetAttribute(const std::string& name, const char* value) const {
    SetAttribute(name, std::string(value));
  }
  bool HasAttribute(const std::string& name) const;
  /// Reads a one-value numeric attribute; throws Hdf5Error(Child(name), …)
  /// unless it is an integer (for integer T) or a number (for floating T).
  void ReadAttribute(const std::string& name, Scalar type, void* value) const;
  template <typename T>
  T Attribute(const std::string& name) const {
    T value{};
    ReadAttribute(name, ScalarOf<T>::value, &value);
    return value;
  }
  /// Reads a string attribute (variable or fixed length).
  std::string StringAttribute(const std::string& name) const;

  /// Attributes on a child dataset or group.
  Node OpenObject(const std::string& name) const;

 private:
  Node(Hid id, std::string path) : id_(std::move(id)), path_(std::move(path)) {}
  [[noreturn]] void ThrowShape(const std::string& name, const std::string& rule) const;
  Hid OpenDataset(const std::string& name) const;

  Hid id_;
  std::string path_;
};

/// Writes a whole HDF5 file at `path` atomically (WriteAtomically): `write`
/// fills the root of a new file at the temporary path, which is then flushed
/// and closed checked (Node::CloseFile) before it is renamed. An Hdf5Error
/// becomes std::runtime_error("cannot write <path>: <object> <what>").
void WriteFileAtomically(const std::string& path, const std::function<void(Node& root)>& write);

}  // namespace stowsim::io::internal
