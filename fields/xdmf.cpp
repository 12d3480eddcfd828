#include "fields/xdmf.hpp"

#include <fstream>
#include <stdexcept>
#include <vector>

namespace drumseg::fields {

namespace {

struct Kind {
  const char* number_type;
  int precision;
};

Kind kind_of(const std::string& dataset) {
  if (dataset.ends_with("/species")) return {"UChar", 1};
  if (dataset.ends_with("/id")) return {"Int", 8};
  if (dataset.ends_with("/label") || dataset.find("/fields/n_") != std::string::npos) return {"Int", 4};
  return {"Float", 8};
}

std::string item(const std::string& ref, const std::string& dataset, const std::string& dims) {
  const Kind k = kind_of(dataset);
  return "<DataItem Format=\"HDF\" NumberType=\"" + std::string(k.number_type) + "\" Precision=\"" +
         std::to_string(k.precision) + "\" Dimensions=\"" + dims + "\">" + ref + ":" + dataset + "</DataItem>";
}

}  // namespace

void write_xdmf(const h5::File& run, const std::string& ref, const std::string& xdmf_path) {
  std::ofstream out(xdmf_path);
  if (!out) throw std::runtime_error(xdmf_path + ": cannot write");
  out << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n";
  if (run.exists("/snapshots") && !run.children("/snapshots").empty()) {
    out << "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const std::string& name : run.children("/snapshots")) {
      const std::string g = "/snapshots/" + name;
      // A compact copy's snapshots (drumseg compact) keep no full positions and velocities.
      if (!run.exists(g + "/x") || !run.exists(g + "/y") || !run.exists(g + "/vx")) continue;
      const std::string n = std::to_string(run.dims(g + "/x").at(0));
      out << "<Grid Name=\"snapshot " << name << "\" GridType=\"Uniform\">\n<Time Value=\""
          << run.attr_double(g, "rotations") << "\"/>\n<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
          << "\"/>\n<Geometry GeometryType=\"X_Y_Z\">" << item(ref, g + "/x", n) << item(ref, g + "/y", n)
          << item(ref, g + "/z", n) << "</Geometry>\n";
      for (const char* a : {"radius", "species", "label", "id"})
        if (run.exists(g + "/" + a))
          out << "<Attribute Name=\"" << a << "\" AttributeType=\"Scalar\" Center=\"Node\">" << item(ref, g + "/" + a, n)
              << "</Attribute>\n";
      out << "<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">"
          << "<DataItem ItemType=\"Function\" Function=\"JOIN($0, $1, $2)\" Dimensions=\"" << n << " 3\">"
          << item(ref, g + "/vx", n) << item(ref, g + "/vy", n) << item(ref, g + "/vz", n) << "</DataItem></Attribute>\n";
      out << "</Grid>\n";
    }
    out << "</Grid>\n";
  }
  const auto nz = run.dims("/fields/z").at(0);
  const auto nt = run.dims("/fields/rotations").at(0);
  const std::string dims = std::to_string(nt) + " " + std::to_string(nz);
  out << "<Grid Name=\"fields\" GridType=\"Uniform\">\n<Topology TopologyType=\"2DRectMesh\" Dimensions=\"" << dims
      << "\"/>\n<Geometry GeometryType=\"VXVY\">" << item(ref, "/fields/z", std::to_string(nz))
      << item(ref, "/fields/rotations", std::to_string(nt)) << "</Geometry>\n";
  for (const std::string& name : run.children("/fields")) {
    const std::string path = "/fields/" + name;
    const auto d = run.dims(path);
    if (d.size() != 2 || d[1] != nz) continue;
    // A killed run's appendable datasets may be a row longer than /fields/rotations: take nt rows.
    const Kind k = kind_of(path);
    out << "<Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">"
        << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << dims << "\">"
        << "<DataItem Dimensions=\"3 2\" Format=\"XML\">0 0 1 1 " << dims << "</DataItem>"
        << "<DataItem Format=\"HDF\" NumberType=\"" << k.number_type << "\" Precision=\"" << k.precision
        << "\" Dimensions=\"" << d[0] << " " << d[1] << "\">" << ref << ":" << path << "</DataItem></DataItem></Attribute>\n";
  }
  out << "</Grid>\n</Domain>\n</Xdmf>\n";
  if (!out) throw std::runtime_error(xdmf_path + ": write failed");
}

}  // namespace drumseg::fields
