#include "fields/h5.hpp"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <numeric>

namespace drumseg::fields::h5 {

namespace {

// HDF5 prints its whole error stack to stderr by default; we report one line instead.
void silence_hdf5_errors() {
  static const bool silenced = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
}

[[noreturn]] void throw_error(const std::string& file, const std::string& what,
                              const std::string& object) {
  throw Error(file + ": " + what + (object.empty() ? "" : " " + object));
}

std::string parent_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos || slash == 0) return "/";
  return path.substr(0, slash);
}

Handle open_dataset(const File& file, const std::string& path) {
  Handle ds(H5Dopen2(file.id(), path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) throw_error(file.path(), "cannot open dataset", path);
  return ds;
}

hsize_t element_count(const std::vector<hsize_t>& dims) {
  return std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>());
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    if (valid() && closer_) closer_(id_);
    id_ = o.id_;
    closer_ = o.closer_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

// Errors cannot escape a destructor; File::close is the checked path.
Handle::~Handle() {
  if (valid() && closer_) closer_(id_);
}

hid_t Handle::release() {
  const hid_t id = id_;
  id_ = H5I_INVALID_HID;
  return id;
}

void File::fail(const std::string& what, const std::string& object) const {
  throw_error(path_, what, object);
}

File File::create(const std::string& path) {
  silence_hdf5_errors();
  // Default libver on purpose: newer superblocks carry a "file open" flag that leaves a
  // killed run's file unreadable until h5clear is run on it.
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw_error(path, "cannot create file", "");
  return File(Handle(id, H5Fclose), path);
}

File File::open(const std::string& path, Mode mode) {
  silence_hdf5_errors();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw_error(path, "cannot open file: no such file", "");
  const unsigned flags = mode == Mode::read_only ? H5F_ACC_RDONLY : H5F_ACC_RDWR;
  const hid_t id = H5Fopen(path.c_str(), flags, H5P_DEFAULT);
  if (id < 0) throw_error(path, "cannot open file: not an HDF5 file, or not accessible", "");
  return File(Handle(id, H5Fclose), path);
}

void File::flush() {
  if (H5Fflush(file_.get(), H5F_SCOPE_GLOBAL) < 0) fail("cannot flush file", "");
}

void File::close() {
  if (!file_.valid()) return;
  open_datasets_.clear();
  if (H5Fclose(file_.release()) < 0) fail("cannot close file", "");
}

bool File::exists(const std::string& path) const {
  if (path.empty() || path.front() != '/') fail("object path must be absolute:", path);
  // H5Lexists fails rather than answering false when an intermediate link is missing, so
  // walk the path one component at a time.
  std::size_t pos = 1;
  while (pos < path.size()) {
    const auto next = std::min(path.find('/', pos), path.size());
    const std::string prefix = path.substr(0, next);
    const htri_t found = H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT);
    if (found < 0) fail("cannot look up", prefix);
    if (found == 0) return false;
    if (next < path.size()) {
      // A dataset on the way cannot contain anything.
      const Handle object(H5Oopen(file_.get(), prefix.c_str(), H5P_DEFAULT), H5Oclose);
      if (!object.valid()) return false;  // dangling soft link
      const H5I_type_t type = H5Iget_type(object.get());
      if (type == H5I_BADID) fail("cannot query type of", prefix);
      if (type != H5I_GROUP) return false;
    }
    pos = next + 1;
  }
  return true;
}

void File::create_group(const std::string& path) {
  if (exists(path)) return;
  const Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  if (!lcpl.valid() || H5Pset_create_intermediate_group(lcpl.get(), 1) < 0)
    fail("cannot set up creation of group", path);
  const Handle group(H5Gcreate2(file_.get(), path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
                     H5Gclose);
  if (!group.valid()) fail("cannot create group", path);
}

void File::ensure_parent(const std::string& path) {
  if (path.empty() || path.front() != '/') fail("object path must be absolute:", path);
  create_group(parent_of(path));
}

void File::forget_open(const std::string& path) {
  const std::string below = path == "/" ? path : path + "/";
  std::erase_if(open_datasets_, [&](const auto& entry) {
    return entry.first == path || entry.first.starts_with(below);
  });
}

hid_t File::appendable(const std::string& path) {
  const auto found = open_datasets_.find(path);
  if (found != open_datasets_.end()) return found->second.get();
  Handle ds = open_dataset(*this, path);
  const hid_t id = ds.get();
  open_datasets_.emplace(path, std::move(ds));
  return id;
}

void File::remove(const std::string& path) {
  forget_open(path);
  if (!exists(path)) return;
  if (H5Ldelete(file_.get(), path.c_str(), H5P_DEFAULT) < 0) fail("cannot remove", path);
}

std::vector<std::string> File::children(const std::string& group) const {
  const Handle g(H5Gopen2(file_.get(), group.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) fail("cannot open group", group);
  std::vector<std::string> names;
  const auto collect = [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
  };
  if (H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names) < 0)
    fail("cannot list group", group);
  std::sort(names.begin(), names.end());
  return names;
}

namespace {

Handle utf8_string_type() {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (!type.valid() || H5Tset_size(type.get(), H5T_VARIABLE) < 0 ||
      H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0)
    return Handle();
  return type;
}

Handle scalar_space() { return Handle(H5Screate(H5S_SCALAR), H5Sclose); }

// Reads a one-element string of either flavour (variable or fixed length) through the
// caller's read function, which reads into a buffer using the given memory type. The
// stored type serves as memory type so that no character-set conversion is asked for.
template <class ReadFn>
bool read_one_string(hid_t stored_type, hid_t space, ReadFn read, std::string& out) {
  if (H5Tget_class(stored_type) != H5T_STRING) return false;
  if (H5Sget_simple_extent_npoints(space) != 1) return false;
  const htri_t variable = H5Tis_variable_str(stored_type);
  if (variable < 0) return false;
  if (variable > 0) {
    char* text = nullptr;
    if (read(stored_type, static_cast<void*>(&text)) < 0) return false;
    out = text ? text : "";
    H5free_memory(text);
    return true;
  }
  const std::size_t size = H5Tget_size(stored_type);
  if (size == 0) return false;
  std::string buffer(size, '\0');
  if (read(stored_type, static_cast<void*>(buffer.data())) < 0) return false;
  // Fixed-length strings are padded with NULs or spaces depending on the writer.
  const auto end = buffer.find('\0');
  if (end != std::string::npos) buffer.resize(end);
  if (H5Tget_strpad(stored_type) == H5T_STR_SPACEPAD)
    buffer.erase(buffer.find_last_not_of(' ') + 1);
  out = std::move(buffer);
  return true;
}

}  // namespace

namespace {

std::string attr_label(const std::string& name) { return "attribute '" + name + "' of"; }

// Creates (replacing) a scalar attribute and writes one value of the given memory type.
void write_scalar_attr(const File& file, const std::string& object, const std::string& name,
                       hid_t type, const void* value) {
  const Handle obj(H5Oopen(file.id(), object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.valid()) throw_error(file.path(), "cannot open object", object);
  const htri_t present = H5Aexists(obj.get(), name.c_str());
  if (present < 0) throw_error(file.path(), "cannot look up " + attr_label(name), object);
  if (present > 0 && H5Adelete(obj.get(), name.c_str()) < 0)
    throw_error(file.path(), "cannot replace " + attr_label(name), object);
  const Handle space = scalar_space();
  if (!space.valid()) throw_error(file.path(), "cannot make dataspace for " + attr_label(name), object);
  const Handle attr(H5Acreate2(obj.get(), name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    H5Aclose);
  if (!attr.valid()) throw_error(file.path(), "cannot create " + attr_label(name), object);
  if (H5Awrite(attr.get(), type, value) < 0)
    throw_error(file.path(), "cannot write " + attr_label(name), object);
}

Handle open_attr(const File& file, const std::string& object, const std::string& name) {
  const Handle obj(H5Oopen(file.id(), object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.valid()) throw_error(file.path(), "cannot open object", object);
  Handle attr(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) throw_error(file.path(), "cannot open " + attr_label(name), object);
  return attr;
}

template <class T>
T read_scalar_attr(const File& file, const std::string& object, const std::string& name) {
  const Handle attr = open_attr(file, object, name);
  const Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (!space.valid() || H5Sget_simple_extent_npoints(space.get()) != 1)
    throw_error(file.path(), attr_label(name) + " is not a scalar:", object);
  T value{};
  if (H5Aread(attr.get(), Type<T>::native(), &value) < 0)
    throw_error(file.path(), "cannot read " + attr_label(name), object);
  return value;
}

}  // namespace

void File::set_attr(const std::string& object, const std::string& name, double value) {
  write_scalar_attr(*this, object, name, H5T_NATIVE_DOUBLE, &value);
}

void File::set_attr(const std::string& object, const std::string& name, std::int64_t value) {
  write_scalar_attr(*this, object, name, H5T_NATIVE_INT64, &value);
}

void File::set_attr(const std::string& object, const std::string& name, const std::string& value) {
  const Handle type = utf8_string_type();
  if (!type.valid()) fail("cannot make string type for " + attr_label(name), object);
  const char* text = value.c_str();
  write_scalar_attr(*this, object, name, type.get(), &text);
}

bool File::has_attr(const std::string& object, const std::string& name) const {
  const Handle obj(H5Oopen(file_.get(), object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.valid()) fail("cannot open object", object);
  const htri_t present = H5Aexists(obj.get(), name.c_str());
  if (present < 0) fail("cannot look up " + attr_label(name), object);
  return present > 0;
}

double File::attr_double(const std::string& object, const std::string& name) const {
  return read_scalar_attr<double>(*this, object, name);
}

std::int64_t File::attr_int(const std::string& object, const std::string& name) const {
  return read_scalar_attr<std::int64_t>(*this, object, name);
}

std::string File::attr_string(const std::string& object, const std::string& name) const {
  const Handle attr = open_attr(*this, object, name);
  const Handle type(H5Aget_type(attr.get()), H5Tclose);
  const Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (!type.valid() || !space.valid()) fail("cannot inspect " + attr_label(name), object);
  std::string text;
  const auto read = [&](hid_t mem, void* buf) { return H5Aread(attr.get(), mem, buf); };
  if (!read_one_string(type.get(), space.get(), read, text))
    fail("cannot read string " + attr_label(name), object);
  return text;
}

namespace {

std::vector<hsize_t> extent(const File& file, hid_t dataset, const std::string& path) {
  const Handle space(H5Dget_space(dataset), H5Sclose);
  if (!space.valid()) throw_error(file.path(), "cannot get dataspace of", path);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw_error(file.path(), "cannot get rank of", path);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
    throw_error(file.path(), "cannot get dimensions of", path);
  return dims;
}

}  // namespace

template <class T>
void File::write(const std::string& path, const std::vector<T>& data, std::vector<hsize_t> dims) {
  write_dataset(path, data, std::move(dims), false);
}

template <class T>
void File::write_packed(const std::string& path, const std::vector<T>& data, std::vector<hsize_t> dims) {
  write_dataset(path, data, std::move(dims), true);
}

template <class T>
void File::write_dataset(const std::string& path, const std::vector<T>& data, std::vector<hsize_t> dims, bool packed) {
  if (dims.empty()) dims = {static_cast<hsize_t>(data.size())};
  if (element_count(dims) != data.size())
    fail("dimensions do not match the number of elements for dataset", path);
  remove(path);
  ensure_parent(path);
  const Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  if (!space.valid()) fail("cannot make dataspace for", path);
  const Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (packed && !data.empty()) {
    // Chunks of about 1 MiB along the first dimension: whole rows, each compressed on its own.
    std::vector<hsize_t> chunk = dims;
    const hsize_t row = element_count(dims) / dims[0] * sizeof(T);
    chunk[0] = std::clamp<hsize_t>((hsize_t{1} << 20) / std::max<hsize_t>(row, 1), 1, dims[0]);
    if (H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0 || H5Pset_shuffle(dcpl.get()) < 0 ||
        H5Pset_deflate(dcpl.get(), 6) < 0)
      fail("cannot set compression for", path);
  }
  const Handle ds(H5Dcreate2(file_.get(), path.c_str(), Type<T>::native(), space.get(), H5P_DEFAULT,
                             dcpl.get(), H5P_DEFAULT),
                  H5Dclose);
  if (!ds.valid()) fail("cannot create dataset", path);
  // HDF5 rejects a null buffer even for zero elements, and there is nothing to write.
  if (data.empty()) return;
  if (H5Dwrite(ds.get(), Type<T>::native(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    fail("cannot write dataset", path);
}

void File::copy_from(const File& source, const std::string& path) {
  remove(path);
  ensure_parent(path);
  if (H5Ocopy(source.id(), path.c_str(), file_.get(), path.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
    fail("cannot copy from " + source.path() + " the object", path);
}

template <class T> std::vector<T> File::read(const std::string& path) const {
  const Handle ds = open_dataset(*this, path);
  const std::vector<hsize_t> dims = extent(*this, ds.get(), path);
  std::vector<T> data(element_count(dims));
  if (data.empty()) return data;
  if (H5Dread(ds.get(), Type<T>::native(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    fail("cannot read (or convert) dataset", path);
  return data;
}

void File::write_string(const std::string& path, const std::string& text) {
  remove(path);
  ensure_parent(path);
  const Handle type = utf8_string_type();
  const Handle space = scalar_space();
  if (!type.valid() || !space.valid()) fail("cannot make string type for", path);
  const Handle ds(
      H5Dcreate2(file_.get(), path.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!ds.valid()) fail("cannot create dataset", path);
  const char* chars = text.c_str();
  if (H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &chars) < 0)
    fail("cannot write dataset", path);
}

std::string File::read_string(const std::string& path) const {
  const Handle ds = open_dataset(*this, path);
  const Handle type(H5Dget_type(ds.get()), H5Tclose);
  const Handle space(H5Dget_space(ds.get()), H5Sclose);
  if (!type.valid() || !space.valid()) fail("cannot inspect dataset", path);
  std::string text;
  const auto read = [&](hid_t mem, void* buf) {
    return H5Dread(ds.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
  };
  if (!read_one_string(type.get(), space.get(), read, text)) fail("cannot read string dataset", path);
  return text;
}

std::vector<hsize_t> File::dims(const std::string& path) const {
  const Handle ds = open_dataset(*this, path);
  return extent(*this, ds.get(), path);
}

template <class T>
void File::create_appendable(const std::string& path, hsize_t width, hsize_t chunk_rows) {
  if (width == 0 || chunk_rows == 0) fail("width and chunk rows must be positive for dataset", path);
  remove(path);
  ensure_parent(path);
  const int rank = width == 1 ? 1 : 2;
  const hsize_t initial[2] = {0, width};
  const hsize_t maximum[2] = {H5S_UNLIMITED, width};
  const hsize_t chunk[2] = {chunk_rows, width};
  const Handle space(H5Screate_simple(rank, initial, maximum), H5Sclose);
  if (!space.valid()) fail("cannot make dataspace for", path);
  const Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (!dcpl.valid() || H5Pset_chunk(dcpl.get(), rank, chunk) < 0) fail("cannot set up chunking for", path);
  const Handle ds(
      H5Dcreate2(file_.get(), path.c_str(), Type<T>::native(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
      H5Dclose);
  if (!ds.valid()) fail("cannot create dataset", path);
}

template <class T> void File::append_row(const std::string& path, const T* row, hsize_t width) {
  const hid_t ds = appendable(path);
  std::vector<hsize_t> dims = extent(*this, ds, path);
  const bool fits = (dims.size() == 1 && width == 1) || (dims.size() == 2 && dims[1] == width);
  if (!fits) fail("row width " + std::to_string(width) + " does not match dataset", path);
  const hsize_t row_index = dims[0];
  dims[0] += 1;
  if (H5Dset_extent(ds, dims.data()) < 0) fail("cannot extend dataset", path);
  const Handle file_space(H5Dget_space(ds), H5Sclose);
  if (!file_space.valid()) fail("cannot get dataspace of", path);
  const hsize_t start[2] = {row_index, 0};
  const hsize_t count[2] = {1, width};
  if (H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0)
    fail("cannot select row of", path);
  const Handle mem_space(H5Screate_simple(1, &width, nullptr), H5Sclose);
  if (!mem_space.valid()) fail("cannot make dataspace for a row of", path);
  if (H5Dwrite(ds, Type<T>::native(), mem_space.get(), file_space.get(), H5P_DEFAULT, row) < 0)
    fail("cannot write row to dataset", path);
}

void File::truncate_rows(const std::string& path, hsize_t rows) {
  const hid_t ds = appendable(path);
  std::vector<hsize_t> dims = extent(*this, ds, path);
  if (dims.empty()) fail("cannot truncate scalar dataset", path);
  if (rows > dims[0]) fail("truncate_rows cannot grow dataset", path);
  dims[0] = rows;
  if (H5Dset_extent(ds, dims.data()) < 0) fail("cannot truncate dataset", path);
}

hsize_t File::rows(const std::string& path) const {
  const std::vector<hsize_t> d = dims(path);
  if (d.empty()) fail("scalar dataset has no rows:", path);
  return d[0];
}

#define DRUMSEG_H5_INSTANTIATE(T)                                                                  \
  template void File::write<T>(const std::string&, const std::vector<T>&, std::vector<hsize_t>); \
  template void File::write_packed<T>(const std::string&, const std::vector<T>&, std::vector<hsize_t>); \
  template std::vector<T> File::read<T>(const std::string&) const;                              \
  template void File::create_appendable<T>(const std::string&, hsize_t, hsize_t);              \
  template void File::append_row<T>(const std::string&, const T*, hsize_t);

DRUMSEG_H5_INSTANTIATE(double)
DRUMSEG_H5_INSTANTIATE(float)
DRUMSEG_H5_INSTANTIATE(std::int32_t)
DRUMSEG_H5_INSTANTIATE(std::int64_t)
DRUMSEG_H5_INSTANTIATE(std::uint8_t)
DRUMSEG_H5_INSTANTIATE(std::uint64_t)

#undef DRUMSEG_H5_INSTANTIATE

}  // namespace drumseg::fields::h5
