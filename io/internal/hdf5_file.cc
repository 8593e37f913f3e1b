#include "io/internal/hdf5_file.h"

#include <algorithm>
#include <cassert>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/atomic_file.h"

namespace stowsim::io::internal {
namespace {

std::mutex& Hdf5Mutex() {
  static std::mutex mutex;
  return mutex;
}

/// The innermost description on HDF5's default error stack (e.g. "truncated
/// file: eof = …"), or "" when the stack is empty. Call right after a failure.
std::string LastHdf5Message() {
  std::string message;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* err, void* data) -> herr_t {
        if (err->desc && *err->desc) *static_cast<std::string*>(data) = err->desc;
        return 0;
      },
      &message);
  return message;
}

/// A failed write or read of the file itself: HDF5's description holds the
/// errno after its timestamp and the file's name ("file write failed: time =
/// …, errno = 28, error message = 'No space left on device', …"); this keeps
/// the first words and the system's message ("file write failed: No space left
/// on device"), one line. Other descriptions are returned as they are.
std::string SystemErrorOf(const std::string& detail) {
  const size_t at = detail.find("errno = ");
  if (at == std::string::npos) return detail;
  const int error = std::atoi(detail.c_str() + at + 8);
  const std::string head = detail.substr(0, detail.find(':'));
  return head + ": " + std::strerror(error);
}

[[noreturn]] void Fail(const std::string& object, const std::string& what) {
  const std::string detail = SystemErrorOf(LastHdf5Message());
  throw Hdf5Error(object, detail.empty() ? what : what + " (HDF5: " + detail + ")");
}

Hid Check(hid_t id, Hid::Closer close, const std::string& object, const std::string& what) {
  if (id < 0) Fail(object, what);
  return Hid(id, close);
}

void Check(herr_t status, const std::string& object, const std::string& what) {
  if (status < 0) Fail(object, what);
}

bool IsInteger(Scalar s) { return s != Scalar::kFloat32 && s != Scalar::kFloat64; }

size_t SizeOf(Scalar s) {
  switch (s) {
    case Scalar::kUint8:
    case Scalar::kInt8:
      return 1;
    case Scalar::kInt32:
    case Scalar::kFloat32:
      return 4;
    case Scalar::kInt64:
    case Scalar::kUint64:
    case Scalar::kFloat64:
      return 8;
  }
  return 0;
}

Hid Space(const std::vector<hsize_t>& dims, const std::string& object) {
  if (dims.empty()) return Check(H5Screate(H5S_SCALAR), H5Sclose, object, "dataspace failed");
  return Check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
               object, "dataspace failed");
}

/// A group or dataset creation list without timestamps (deterministic bytes).
Hid CreationList(hid_t cls, const std::string& object) {
  Hid list = Check(H5Pcreate(cls), H5Pclose, object, "property list failed");
  Check(H5Pset_obj_track_times(list.get(), 0), object, "cannot turn off timestamps");
  return list;
}

/// A variable-length UTF-8 string type.
Hid VarString(const std::string& object) {
  Hid type = Check(H5Tcopy(H5T_C_S1), H5Tclose, object, "string type failed");
  Check(H5Tset_size(type.get(), H5T_VARIABLE), object, "string type failed");
  Check(H5Tset_cset(type.get(), H5T_CSET_UTF8), object, "string type failed");
  return type;
}

hsize_t Elements(const std::vector<hsize_t>& dims) {
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  return n;
}

std::vector<hsize_t> Extent(hid_t space, const std::string& object) {
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) Fail(object, "unreadable dataspace");
  std::vector<hsize_t> dims(rank);
  if (rank > 0 && H5Sget_simple_extent_dims(space, dims.data(), nullptr) < 0)
    Fail(object, "unreadable dataspace");
  return dims;
}

std::string ShapeText(const std::vector<hsize_t>& dims) {
  std::string s = "[";
  for (size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + "]";
}

/// Deflate, the one compression stowsim writes, packs at most 1032 bytes into one.
constexpr double kMaxCompression = 1032;

/// Refuses, before anything is allocated for it, an object whose dataspace
/// claims more bytes (`elements` of `element_size`) than its file can hold even
/// compressed: a damaged file's dimensions (a shard claiming 10^9 episodes'
/// pixels) would otherwise ask for terabytes. The element count is computed
/// without overflow.
void CheckClaimedBytes(hid_t obj, const std::vector<hsize_t>& dims, size_t element_size,
                       const std::string& object) {
  double claimed = static_cast<double>(element_size);
  for (hsize_t d : dims) claimed *= static_cast<double>(d);
  const hid_t file = H5Iget_file_id(obj);
  hsize_t file_size = 0;
  const herr_t status = file < 0 ? -1 : H5Fget_filesize(file, &file_size);
  if (file >= 0) H5Fclose(file);
  if (status < 0) Fail(object, "unreadable file size");
  const double most = kMaxCompression * static_cast<double>(file_size) + 65536;
  if (claimed > most) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "%s claims %.3g bytes, more than a file of %llu bytes holds (deflate packs at "
                  "most 1032:1): the file is damaged",
                  ShapeText(dims).c_str(), claimed, static_cast<unsigned long long>(file_size));
    throw Hdf5Error(object, text);
  }
}

/// Reads all strings of a dataset (is_attribute = false) or attribute, variable
/// or fixed length. `space` and `file_type` belong to `obj`.
std::vector<std::string> ReadStringValues(hid_t obj, bool is_attribute, hid_t file_type,
                                          hid_t space, const std::string& object) {
  if (H5Tget_class(file_type) != H5T_STRING) throw Hdf5Error(object, "not a string");
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0) Fail(object, "unreadable dataspace");
  // Each string takes at least one byte of the file (a variable-length one, a
  // 16-byte heap reference).
  CheckClaimedBytes(obj, {static_cast<hsize_t>(n)}, 1, object);
  std::vector<std::string> out;
  out.reserve(n);
  const auto read = [&](hid_t mem_type, void* buffer) {
    const herr_t status = is_attribute
                              ? H5Aread(obj, mem_type, buffer)
                              : H5Dread(obj, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
    Check(status, object, "unreadable");
  };
  if (n == 0) return out;
  const htri_t variable = H5Tis_variable_str(file_type);
  if (variable < 0) Fail(object, "unreadable string type");
  if (variable) {
    Hid mem_type = VarString(object);
    Check(H5Tset_cset(mem_type.get(), H5Tget_cset(file_type)), object, "string type failed");
    std::vector<char*> pointers(n, nullptr);
    read(mem_type.get(), pointers.data());
    for (char* p : pointers) out.emplace_back(p ? p : "");
#if H5_VERSION_GE(1, 12, 0)
    H5Treclaim(mem_type.get(), space, H5P_DEFAULT, pointers.data());
#else
    H5Dvlen_reclaim(mem_type.get(), space, H5P_DEFAULT, pointers.data());
#endif
  } else {
    const size_t size = H5Tget_size(file_type);
    if (size == 0) Fail(object, "unreadable string type");
    Hid mem_type = Check(H5Tcopy(H5T_C_S1), H5Tclose, object, "string type failed");
    Check(H5Tset_size(mem_type.get(), size), object, "string type failed");
    std::vector<char> buffer(size * n);
    read(mem_type.get(), buffer.data());
    for (hssize_t i = 0; i < n; ++i) {
      const char* p = buffer.data() + i * size;
      out.emplace_back(p, strnlen(p, size));
    }
  }
  return out;
}

}  // namespace

Hdf5Session::Hdf5Session() : lock_(Hdf5Mutex()) {
  // Before any other HDF5 call of the process; fails harmlessly when something
  // else (h5py in the same Python process) opened the library first.
  static const herr_t no_shutdown_at_exit = H5dont_atexit();
  (void)no_shutdown_at_exit;
  H5Eget_auto2(H5E_DEFAULT, &old_func_, &old_data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

Hdf5Session::~Hdf5Session() { H5Eset_auto2(H5E_DEFAULT, old_func_, old_data_); }

Hid& Hid::operator=(Hid&& other) noexcept {
  if (this != &other) {
    Reset();
    id_ = other.id_;
    close_ = other.close_;
    other.id_ = -1;
  }
  return *this;
}

void Hid::Reset() {
  if (id_ >= 0 && close_) close_(id_);
  id_ = -1;
}

hid_t NativeType(Scalar s) {
  switch (s) {
    case Scalar::kUint8:
      return H5T_NATIVE_UINT8;
    case Scalar::kInt8:
      return H5T_NATIVE_INT8;
    case Scalar::kInt32:
      return H5T_NATIVE_INT32;
    case Scalar::kInt64:
      return H5T_NATIVE_INT64;
    case Scalar::kUint64:
      return H5T_NATIVE_UINT64;
    case Scalar::kFloat32:
      return H5T_NATIVE_FLOAT;
    case Scalar::kFloat64:
      return H5T_NATIVE_DOUBLE;
  }
  return -1;
}

hid_t FileType(Scalar s) {
  switch (s) {
    case Scalar::kUint8:
      return H5T_STD_U8LE;
    case Scalar::kInt8:
      return H5T_STD_I8LE;
    case Scalar::kInt32:
      return H5T_STD_I32LE;
    case Scalar::kInt64:
      return H5T_STD_I64LE;
    case Scalar::kUint64:
      return H5T_STD_U64LE;
    case Scalar::kFloat32:
      return H5T_IEEE_F32LE;
    case Scalar::kFloat64:
      return H5T_IEEE_F64LE;
  }
  return -1;
}

CompoundType::CompoundType(size_t struct_size, const std::vector<CompoundMember>& members)
    : members_(members) {
  memory_ = Check(H5Tcreate(H5T_COMPOUND, struct_size), H5Tclose, "compound", "type failed");
  size_t packed = 0;
  for (const CompoundMember& m : members) packed += SizeOf(m.type);
  file_ = Check(H5Tcreate(H5T_COMPOUND, packed), H5Tclose, "compound", "type failed");
  size_t offset = 0;
  for (const CompoundMember& m : members) {
    Check(H5Tinsert(memory_.get(), m.name, m.offset, NativeType(m.type)), m.name, "type failed");
    Check(H5Tinsert(file_.get(), m.name, offset, FileType(m.type)), m.name, "type failed");
    offset += SizeOf(m.type);
  }
}

Hid CompoundType::MemberOnly(const std::string& member) const {
  for (const CompoundMember& m : members_) {
    if (member != m.name) continue;
    Hid type = Check(H5Tcreate(H5T_COMPOUND, SizeOf(m.type)), H5Tclose, member, "type failed");
    Check(H5Tinsert(type.get(), m.name, 0, NativeType(m.type)), member, "type failed");
    return type;
  }
  assert(false && "no such compound member");
  return Hid();
}

Node Node::CreateFile(const std::string& filename) {
  // The file creation list is also the root group's: no timestamps there either.
  Hid fcpl = CreationList(H5P_FILE_CREATE, "file");
  return Node(Check(H5Fcreate(filename.c_str(), H5F_ACC_TRUNC, fcpl.get(), H5P_DEFAULT), H5Fclose,
                    "file", "cannot be created"),
              "");
}

void Node::CloseFile() {
  Check(H5Fflush(id_.get(), H5F_SCOPE_GLOBAL), "file", "cannot be written");
  Check(H5Fclose(id_.Release()), "file", "cannot be written");
}

Node Node::OpenFile(const std::string& filename) {
  const htri_t is_hdf5 = H5Fis_hdf5(filename.c_str());
  if (is_hdf5 < 0) throw Hdf5Error("file", "missing or unreadable");
  if (is_hdf5 == 0) throw Hdf5Error("file", "not an HDF5 file");
  return Node(Check(H5Fopen(filename.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "file",
                    "truncated or damaged"),
              "");
}

std::string Node::Child(const std::string& name) const {
  return path_.empty() ? name : path_ + "/" + name;
}

Node Node::CreateGroup(const std::string& name) const {
  Hid gcpl = CreationList(H5P_GROUP_CREATE, Child(name));
  return Node(Check(H5Gcreate2(id_.get(), name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                    H5Gclose, Child(name), "cannot be created"),
              Child(name));
}

Node Node::OpenGroup(const std::string& name) const {
  if (!Has(name)) throw Hdf5Error(Child(name), "(missing)");
  return Node(Check(H5Gopen2(id_.get(), name.c_str(), H5P_DEFAULT), H5Gclose, Child(name),
                    "not a readable group"),
              Child(name));
}

Node Node::OpenObject(const std::string& name) const {
  if (!Has(name)) throw Hdf5Error(Child(name), "(missing)");
  return Node(Check(H5Oopen(id_.get(), name.c_str(), H5P_DEFAULT), H5Oclose, Child(name),
                    "not a readable object"),
              Child(name));
}

bool Node::Has(const std::string& name) const {
  const htri_t exists = H5Lexists(id_.get(), name.c_str(), H5P_DEFAULT);
  if (exists < 0) Fail(Child(name), "unreadable link");
  return exists > 0;
}

std::vector<std::string> Node::Children() const {
  H5G_info_t info;
  Check(H5Gget_info(id_.get(), &info), path_.empty() ? "/" : path_, "unreadable group");
  std::vector<std::string> names;
  names.reserve(info.nlinks);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size =
        H5Lget_name_by_idx(id_.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (size < 0) Fail(path_.empty() ? "/" : path_, "unreadable group");
    std::string name(size, '\0');
    if (H5Lget_name_by_idx(id_.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), size + 1,
                           H5P_DEFAULT) < 0) {
      Fail(path_.empty() ? "/" : path_, "unreadable group");
    }
    names.push_back(std::move(name));
  }
  return names;
}

void Node::WriteArray(const std::string& name, const std::vector<hsize_t>& dims, Scalar type,
                      const void* data, const Storage& storage) const {
  const std::string object = Child(name);
  Hid space = Space(dims, object);
  Hid dcpl = CreationList(H5P_DATASET_CREATE, object);
  const hsize_t n = Elements(dims);
  if (storage.compress && !dims.empty() && n > 0) {
    // One chunk holding the whole dataset, or whole rows: a fixed layout.
    std::vector<hsize_t> chunk = dims;
    if (storage.chunk_rows > 0) chunk[0] = std::min(storage.chunk_rows, dims[0]);
    Check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), object,
          "cannot chunk");
    if (storage.shuffle) Check(H5Pset_shuffle(dcpl.get()), object, "cannot shuffle");
    Check(H5Pset_deflate(dcpl.get(), storage.gzip_level), object, "gzip is not available");
  }
  Hid dataset = Check(H5Dcreate2(id_.get(), name.c_str(), FileType(type), space.get(), H5P_DEFAULT,
                                 dcpl.get(), H5P_DEFAULT),
                      H5Dclose, object, "cannot be created");
  if (n > 0) {
    Check(H5Dwrite(dataset.get(), NativeType(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data), object,
          "cannot be written");
  }
}

void Node::WriteString(const std::string& name, const std::string& value) const {
  const std::string object = Child(name);
  Hid type = VarString(object);
  Hid space = Space({}, object);
  Hid dcpl = CreationList(H5P_DATASET_CREATE, object);
  Hid dataset = Check(H5Dcreate2(id_.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                 dcpl.get(), H5P_DEFAULT),
                      H5Dclose, object, "cannot be created");
  const char* pointer = value.c_str();
  Check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &pointer), object,
        "cannot be written");
}

void Node::WriteStrings(const std::string& name, const std::vector<std::string>& values) const {
  const std::string object = Child(name);
  Hid type = VarString(object);
  Hid space = Space({values.size()}, object);
  Hid dcpl = CreationList(H5P_DATASET_CREATE, object);
  Hid dataset = Check(H5Dcreate2(id_.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                 dcpl.get(), H5P_DEFAULT),
                      H5Dclose, object, "cannot be created");
  if (values.empty()) return;
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const std::string& v : values) pointers.push_back(v.c_str());
  Check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()), object,
        "cannot be written");
}

void Node::WriteCompound(const std::string& name, const CompoundType& type, size_t count,
                         const void* data, const Storage& storage) const {
  const std::string object = Child(name);
  Hid space = Space({count}, object);
  Hid dcpl = CreationList(H5P_DATASET_CREATE, object);
  if (storage.compress && count > 0) {
    const hsize_t chunk = count;  // one chunk: a fixed, size-independent layout
    Check(H5Pset_chunk(dcpl.get(), 1, &chunk), object, "cannot chunk");
    if (storage.shuffle) Check(H5Pset_shuffle(dcpl.get()), object, "cannot shuffle");
    Check(H5Pset_deflate(dcpl.get(), storage.gzip_level), object, "gzip is not available");
  }
  Hid dataset = Check(H5Dcreate2(id_.get(), name.c_str(), type.file(), space.get(), H5P_DEFAULT,
                                 dcpl.get(), H5P_DEFAULT),
                      H5Dclose, object, "cannot be created");
  if (count == 0) return;
  Check(H5Dwrite(dataset.get(), type.memory(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data), object,
        "cannot be written");
}

Hid Node::OpenDataset(const std::string& name) const {
  if (!Has(name)) throw Hdf5Error(Child(name), "(missing)");
  return Check(H5Dopen2(id_.get(), name.c_str(), H5P_DEFAULT), H5Dclose, Child(name),
               "not a readable dataset");
}

void Node::ThrowShape(const std::string& name, const std::string& rule) const {
  throw Hdf5Error(Child(name), ShapeText(Dims(name)) + " " + rule);
}

std::vector<hsize_t> Node::Dims(const std::string& name) const {
  Hid dataset = OpenDataset(name);
  Hid space = Check(H5Dget_space(dataset.get()), H5Sclose, Child(name), "unreadable dataspace");
  return Extent(space.get(), Child(name));
}

std::vector<hsize_t> Node::ReadArray(const std::string& name, Scalar type,
                                     std::vector<unsigned char>* bytes) const {
  const std::string object = Child(name);
  Hid dataset = OpenDataset(name);
  Hid file_type = Check(H5Dget_type(dataset.get()), H5Tclose, object, "unreadable type");
  const H5T_class_t cls = H5Tget_class(file_type.get());
  if (IsInteger(type) ? cls != H5T_INTEGER : (cls != H5T_FLOAT && cls != H5T_INTEGER)) {
    throw Hdf5Error(object, IsInteger(type) ? "not an integer dataset" : "not a numeric dataset");
  }
  Hid space = Check(H5Dget_space(dataset.get()), H5Sclose, object, "unreadable dataspace");
  std::vector<hsize_t> dims = Extent(space.get(), object);
  CheckClaimedBytes(dataset.get(), dims, SizeOf(type), object);
  const hsize_t n = Elements(dims);
  bytes->assign(n * SizeOf(type), 0);
  if (n > 0) {
    Check(H5Dread(dataset.get(), NativeType(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes->data()),
          object, "unreadable");
  }
  return dims;
}

std::string Node::ReadString(const std::string& name) const {
  const std::vector<std::string> v = ReadStrings(name);
  if (v.size() != 1) ThrowShape(name, "must hold exactly one string");
  return v[0];
}

std::vector<std::string> Node::ReadStrings(const std::string& name) const {
  const std::string object = Child(name);
  Hid dataset = OpenDataset(name);
  Hid file_type = Check(H5Dget_type(dataset.get()), H5Tclose, object, "unreadable type");
  Hid space = Check(H5Dget_space(dataset.get()), H5Sclose, object, "unreadable dataspace");
  return ReadStringValues(dataset.get(), false, file_type.get(), space.get(), object);
}

std::vector<unsigned char> Node::ReadCompound(const std::string& name, hid_t memory_type,
                                              size_t struct_size, size_t* count) const {
  const std::string object = Child(name);
  Hid dataset = OpenDataset(name);
  Hid file_type = Check(H5Dget_type(dataset.get()), H5Tclose, object, "unreadable type");
  if (H5Tget_class(file_type.get()) != H5T_COMPOUND) throw Hdf5Error(object, "not a table");
  Hid space = Check(H5Dget_space(dataset.get()), H5Sclose, object, "unreadable dataspace");
  const std::vector<hsize_t> dims = Extent(space.get(), object);
  if (dims.size() != 1) throw Hdf5Error(object, ShapeText(dims) + ", must be one-dimensional");
  CheckClaimedBytes(dataset.get(), dims, struct_size, object);
  *count = dims[0];
  std::vector<unsigned char> bytes(dims[0] * struct_size, 0);
  if (dims[0] > 0) {
    Check(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()), object,
          "unreadable or lacks a column");
  }
  return bytes;
}

void Node::SetAttribute(const std::string& name, Scalar type, const void* value) const {
  const std::string object = Child(name);
  Hid space = Space({}, object);
  Hid attribute = Check(
      H5Acreate2(id_.get(), name.c_str(), FileType(type), space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose, object, "cannot be created");
  Check(H5Awrite(attribute.get(), NativeType(type), value), object, "cannot be written");
}

void Node::SetAttribute(const std::string& name, const std::string& value) const {
  const std::string object = Child(name);
  Hid type = VarString(object);
  Hid space = Space({}, object);
  Hid attribute =
      Check(H5Acreate2(id_.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
            H5Aclose, object, "cannot be created");
  const char* pointer = value.c_str();
  Check(H5Awrite(attribute.get(), type.get(), &pointer), object, "cannot be written");
}

bool Node::HasAttribute(const std::string& name) const {
  const htri_t exists = H5Aexists(id_.get(), name.c_str());
  if (exists < 0) Fail(Child(name), "unreadable attribute");
  return exists > 0;
}

void Node::ReadAttribute(const std::string& name, Scalar type, void* value) const {
  const std::string object = Child(name);
  if (!HasAttribute(name)) throw Hdf5Error(object, "(missing)");
  Hid attribute = Check(H5Aopen(id_.get(), name.c_str(), H5P_DEFAULT), H5Aclose, object,
                        "unreadable attribute");
  Hid file_type = Check(H5Aget_type(attribute.get()), H5Tclose, object, "unreadable type");
  const H5T_class_t cls = H5Tget_class(file_type.get());
  if (IsInteger(type) ? cls != H5T_INTEGER : (cls != H5T_FLOAT && cls != H5T_INTEGER)) {
    throw Hdf5Error(object, IsInteger(type) ? "(not an integer)" : "(not a number)");
  }
  Hid space = Check(H5Aget_space(attribute.get()), H5Sclose, object, "unreadable dataspace");
  if (H5Sget_simple_extent_npoints(space.get()) != 1) throw Hdf5Error(object, "(not one value)");
  Check(H5Aread(attribute.get(), NativeType(type), value), object, "unreadable attribute");
}

std::string Node::StringAttribute(const std::string& name) const {
  const std::string object = Child(name);
  if (!HasAttribute(name)) throw Hdf5Error(object, "(missing)");
  Hid attribute = Check(H5Aopen(id_.get(), name.c_str(), H5P_DEFAULT), H5Aclose, object,
                        "unreadable attribute");
  Hid file_type = Check(H5Aget_type(attribute.get()), H5Tclose, object, "unreadable type");
  if (H5Tget_class(file_type.get()) != H5T_STRING) throw Hdf5Error(object, "(not a string)");
  Hid space = Check(H5Aget_space(attribute.get()), H5Sclose, object, "unreadable dataspace");
  const std::vector<std::string> v =
      ReadStringValues(attribute.get(), true, file_type.get(), space.get(), object);
  if (v.size() != 1) throw Hdf5Error(object, "(not one string)");
  return v[0];
}

void WriteFileAtomically(const std::string& path, const std::function<void(Node& root)>& write) {
  WriteAtomically(path, [&](const std::string& tmp) {
    Hdf5Session session;
    try {
      Node root = Node::CreateFile(tmp);
      write(root);
      root.CloseFile();
    } catch (const Hdf5Error& e) {
      throw std::runtime_error("cannot write " + path + ": " + e.object() + " " + e.what());
    }
  });
}

}  // namespace stowsim::io::internal
