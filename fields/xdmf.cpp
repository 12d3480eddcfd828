#include "fields/xdmf.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace drumseg::fields {

namespace {

// A dataset's stored element type: 'f' floating point, 'i' signed or 'u' unsigned integer, and its bytes.
struct Element {
  char kind;
  std::size_t bytes;
};

Element element(const h5::File& file, const std::string& dataset) {
  const h5::Handle ds(H5Dopen2(file.id(), dataset.c_str(), H5P_DEFAULT), H5Dclose);
  const h5::Handle type(ds.valid() ? H5Dget_type(ds.get()) : H5I_INVALID_HID, H5Tclose);
  const H5T_class_t c = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
  if (c != H5T_FLOAT && c != H5T_INTEGER)
    throw std::runtime_error(file.path() + ": " + dataset + " holds neither numbers nor integers");
  return {c == H5T_FLOAT ? 'f' : H5Tget_sign(type.get()) == H5T_SGN_NONE ? 'u' : 'i', H5Tget_size(type.get())};
}

// The XDMF number type of a dataset's stored elements, so that a float32 copy (drumseg compact)
// is described as such: the Xdmf3 reader reads the bytes as the light data says.
std::string number_type(const h5::File& file, const std::string& dataset) {
  const Element e = element(file, dataset);
  const std::string name = e.kind == 'f' ? "Float" : e.bytes == 1 ? (e.kind == 'u' ? "UChar" : "Char")
                                                                   : (e.kind == 'u' ? "UInt" : "Int");
  return "NumberType=\"" + name + "\" Precision=\"" + std::to_string(e.bytes) + "\"";
}

std::string item(const h5::File& file, const std::string& ref, const std::string& dataset, const std::string& dims) {
  return "<DataItem Format=\"HDF\" " + number_type(file, dataset) + " Dimensions=\"" + dims + "\">" + ref + ":" +
         dataset + "</DataItem>";
}

// The Xdmf3 reader builds an unstructured grid's points only from one interleaved [n x 3]
// array (it reads neither X_Y_Z nor a JOIN function), and its cells only from a connectivity
// array: the grains' positions, velocities and vertex indices are written interleaved here.
// Coordinates a snapshot lacks (a compact copy keeps z, or x and z) are 0: such grains lie on
// the drum's axis or in the plane y = 0.
template <class T>
void write_interleaved(const h5::File& run, h5::File& grains, const std::string& g, const char* const names[3],
                       const std::string& out, std::size_t n) {
  std::vector<T> v(3 * n, T(0));
  for (int c = 0; c < 3; ++c) {
    if (!run.exists(g + "/" + names[c])) continue;
    const auto column = run.read<T>(g + "/" + names[c]);
    if (column.size() != n) throw std::runtime_error(run.path() + ": " + g + "/" + names[c] + " differs in length from " + g + "/id");
    for (std::size_t i = 0; i < n; ++i) v[3 * i + c] = column[i];
  }
  grains.write(out, v, {static_cast<hsize_t>(n), 3});
}

// Single precision where any coordinate is stored so, as a compact copy stores them.
bool single_precision(const h5::File& run, const std::string& g) {
  for (const char* a : {"x", "y", "z"})
    if (run.exists(g + "/" + a) && element(run, g + "/" + a).bytes == 4) return true;
  return false;
}

// The [n_t x n_z] slice fields on a z-by-rotations grid.
std::string fields_grid(const h5::File& run, const std::string& ref) {
  const auto nz = run.dims("/fields/z").at(0);
  const auto nt = run.dims("/fields/rotations").at(0);
  const std::string dims = std::to_string(nt) + " " + std::to_string(nz);
  std::ostringstream out;
  out << "<Grid Name=\"fields\" GridType=\"Uniform\">\n<Topology TopologyType=\"2DRectMesh\" Dimensions=\"" << dims
      << "\"/>\n<Geometry GeometryType=\"VXVY\">" << item(run, ref, "/fields/z", std::to_string(nz))
      << item(run, ref, "/fields/rotations", std::to_string(nt)) << "</Geometry>\n";
  for (const std::string& name : run.children("/fields")) {
    const std::string path = "/fields/" + name;
    const auto d = run.dims(path);
    if (d.size() != 2 || d[1] != nz || d[0] < nt) continue;
    // A killed run's appendable datasets may be a row longer than /fields/rotations: the reader
    // takes the first nt rows that the light data's dimensions name.
    out << "<Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">" << item(run, ref, path, dims)
        << "</Attribute>\n";
  }
  out << "</Grid>\n";
  return out.str();
}

// One snapshot's grains as a point cloud, their positions (and velocities) written to `grains`.
std::string grains_grid(const h5::File& run, const std::string& ref, h5::File& grains, const std::string& grains_ref,
                        const std::string& name, std::set<std::size_t>& counts) {
  const std::string g = "/snapshots/" + name;
  const std::size_t count = run.dims(g + "/id").at(0);
  const std::string n = std::to_string(count);
  static const char* const position[3] = {"x", "y", "z"};
  static const char* const velocity[3] = {"vx", "vy", "vz"};
  if (single_precision(run, g))
    write_interleaved<float>(run, grains, g, position, g + "/position", count);
  else
    write_interleaved<double>(run, grains, g, position, g + "/position", count);
  if (counts.insert(count).second) {
    std::vector<std::int64_t> index(count);
    std::iota(index.begin(), index.end(), std::int64_t{0});
    grains.write("/vertices/" + n, index);
  }
  std::ostringstream out;
  out << "<Grid Name=\"grains\" GridType=\"Uniform\">\n<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
      << "\" NodesPerElement=\"1\">" << item(grains, grains_ref, "/vertices/" + n, n) << "</Topology>\n"
      << "<Geometry GeometryType=\"XYZ\">" << item(grains, grains_ref, g + "/position", n + " 3") << "</Geometry>\n";
  for (const char* a : {"radius", "species", "label", "id"})
    if (run.exists(g + "/" + a))
      out << "<Attribute Name=\"" << a << "\" AttributeType=\"Scalar\" Center=\"Node\">" << item(run, ref, g + "/" + a, n)
          << "</Attribute>\n";
  if (run.exists(g + "/vx") && run.exists(g + "/vy") && run.exists(g + "/vz")) {
    write_interleaved<double>(run, grains, g, velocity, g + "/velocity", count);
    out << "<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">"
        << item(grains, grains_ref, g + "/velocity", n + " 3") << "</Attribute>\n";
  }
  out << "</Grid>\n";
  return out.str();
}

}  // namespace

void write_xdmf(const h5::File& run, const std::string& ref, const std::string& xdmf_path) {
  std::ofstream out(xdmf_path);
  if (!out) throw std::runtime_error(xdmf_path + ": cannot write");
  out << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n";
  std::vector<std::string> snapshots;
  if (run.exists("/snapshots"))
    for (const std::string& name : run.children("/snapshots"))
      if (run.exists("/snapshots/" + name + "/id")) snapshots.push_back(name);
  const std::string fields = fields_grid(run, ref);
  if (snapshots.empty()) {
    out << fields;
  } else {
    // Xdmf3ReaderS reads the Domain's first grid only: each time step is a spatial collection of
    // that snapshot's grains and the (static) fields, which the reader gives as two pieces.
    const std::string grains_path = xdmf_path + ".h5";
    const std::string grains_ref = std::filesystem::path(grains_path).filename().string();
    h5::File grains = h5::File::create(grains_path);
    std::set<std::size_t> counts;
    out << "<Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const std::string& name : snapshots)
      out << "<Grid Name=\"snapshot " << name << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n<Time Value=\""
          << run.attr_double("/snapshots/" + name, "rotations") << "\"/>\n"
          << grains_grid(run, ref, grains, grains_ref, name, counts) << fields << "</Grid>\n";
    out << "</Grid>\n";
    grains.close();
  }
  out << "</Domain>\n</Xdmf>\n";
  if (!out) throw std::runtime_error(xdmf_path + ": write failed");
}

}  // namespace drumseg::fields
