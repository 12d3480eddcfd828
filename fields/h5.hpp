// A small RAII layer over the HDF5 C API: just what a drumseg run file needs
// (groups, attributes, whole datasets, and datasets appended frame by frame).
// Every HDF5 failure becomes drumseg::fields::h5::Error naming the file and the object.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace drumseg::fields::h5 {

class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// Owns one hid_t and closes it with the matching H5*close.
class Handle {
public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  ~Handle();
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  hid_t release();  // gives up ownership without closing, for a close whose result is checked

private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Element types a dataset may hold.
template <class T> struct Type;
template <> struct Type<double> { static hid_t native() { return H5T_NATIVE_DOUBLE; } };
template <> struct Type<float> { static hid_t native() { return H5T_NATIVE_FLOAT; } };
template <> struct Type<std::int32_t> { static hid_t native() { return H5T_NATIVE_INT32; } };
template <> struct Type<std::int64_t> { static hid_t native() { return H5T_NATIVE_INT64; } };
template <> struct Type<std::uint8_t> { static hid_t native() { return H5T_NATIVE_UINT8; } };
template <> struct Type<std::uint64_t> { static hid_t native() { return H5T_NATIVE_UINT64; } };

class File {
public:
  enum class Mode { read_only, read_write };
  static File create(const std::string& path);  // truncates an existing file
  static File open(const std::string& path, Mode mode);

  const std::string& path() const { return path_; }
  hid_t id() const { return file_.get(); }
  void flush();
  void close();  // explicit close; the destructor closes too

  // Paths are absolute ("/fields/n_small"); groups on the way are created on write.
  bool exists(const std::string& path) const;
  void create_group(const std::string& path);
  void remove(const std::string& path);  // unlinks a dataset or group if it exists
  std::vector<std::string> children(const std::string& group) const;  // sorted names

  // Attributes on any object (group or dataset); written ones replace existing ones.
  void set_attr(const std::string& object, const std::string& name, double value);
  void set_attr(const std::string& object, const std::string& name, std::int64_t value);
  void set_attr(const std::string& object, const std::string& name, const std::string& value);
  bool has_attr(const std::string& object, const std::string& name) const;
  double attr_double(const std::string& object, const std::string& name) const;
  std::int64_t attr_int(const std::string& object, const std::string& name) const;
  std::string attr_string(const std::string& object, const std::string& name) const;

  // Whole datasets, row-major; dims empty means 1-D of data.size(). Replaces an existing one.
  template <class T>
  void write(const std::string& path, const std::vector<T>& data, std::vector<hsize_t> dims = {});
  // The same, chunked and compressed (byte shuffle, deflate): for files written once, never
  // appended to (a compressed run file is a compact copy; see the appendable datasets below).
  template <class T>
  void write_packed(const std::string& path, const std::vector<T>& data, std::vector<hsize_t> dims = {});
  template <class T> std::vector<T> read(const std::string& path) const;
  void write_string(const std::string& path, const std::string& text);  // scalar variable-length string
  // Copies a group or dataset of another file, with its attributes and everything below it.
  void copy_from(const File& source, const std::string& path);
  std::string read_string(const std::string& path) const;
  std::vector<hsize_t> dims(const std::string& path) const;

  // Extendible datasets: rows of fixed width (width 1 makes a 1-D series), chunked and left
  // unfiltered: a compressed chunk changes size and moves at each flush, and a process killed
  // during that flush left 18 % of run files unreadable (60 random kills); fixed-size chunks
  // are rewritten in place, and 260 random kills left every file readable (tests/e2e).
  // append_row grows the first dimension by one.
  template <class T>
  void create_appendable(const std::string& path, hsize_t width, hsize_t chunk_rows = 64);
  template <class T> void append_row(const std::string& path, const T* row, hsize_t width);
  template <class T> void append_row(const std::string& path, const std::vector<T>& row) {
    append_row(path, row.data(), row.size());
  }
  void truncate_rows(const std::string& path, hsize_t rows);  // shrink the first dimension
  hsize_t rows(const std::string& path) const;

private:
  File(Handle file, std::string path) : file_(std::move(file)), path_(std::move(path)) {}
  void ensure_parent(const std::string& path);
  template <class T>
  void write_dataset(const std::string& path, const std::vector<T>& data, std::vector<hsize_t> dims, bool packed);
  [[noreturn]] void fail(const std::string& what, const std::string& object) const;
  hid_t appendable(const std::string& path);
  void forget_open(const std::string& path);

  Handle file_;
  std::string path_;
  // Appendable datasets stay open: closing one writes its partial chunk to disk at once,
  // and rewrites between flushes can overwrite the space that the last flushed state uses.
  std::map<std::string, Handle> open_datasets_;
};

}  // namespace drumseg::fields::h5
