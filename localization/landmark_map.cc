#include "localization/landmark_map.h"

#include <fstream>
#include <set>
#include <sstream>

#include "worlds/atomic_file.h"
#include "worlds/input_error.h"
#include "worlds/yaml_reader.h"

namespace semloc {

void LandmarkMap::Add(Landmark l) {
  if (l.id < 0) l.id = next_id_;
  next_id_ = std::max(next_id_, l.id + 1);
  containers_[static_cast<int>(l.cls)].push_back(l);
}

size_t LandmarkMap::Size() const {
  size_t n = 0;
  for (const auto& c : containers_) n += c.size();
  return n;
}

std::vector<Landmark> LandmarkMap::All() const {
  std::vector<Landmark> out;
  for (const auto& c : containers_) out.insert(out.end(), c.begin(), c.end());
  return out;
}

std::string LandmarkMapToYaml(const LandmarkMap& m) {
  std::ostringstream o;
  o << "# semloc semantic layer: landmark containers, one per class (map frame, metres).\n";
  o << "schema_version: " << kSemanticSchemaVersion << "\n";
  o << "frame: map\n";
  o << "containers:";
  bool any = false;
  for (int c = 0; c < kObjectClassCount; ++c) {
    const auto& container = m.Container(static_cast<ObjectClass>(c));
    if (container.empty()) continue;
    if (!any) o << "\n";
    any = true;
    o << "  " << ObjectClassName(static_cast<ObjectClass>(c)) << ":\n";
    for (const Landmark& l : container) {
      o << "    - {id: " << l.id << ", centroid: [" << FormatNumber(l.centroid.x) << ", "
        << FormatNumber(l.centroid.y) << "], yaw_rad: " << FormatNumber(l.yaw_rad)
        << ", extent_m: [" << FormatNumber(l.length_m) << ", " << FormatNumber(l.width_m)
        << "], observations: " << l.observations << ", confidence: " << FormatNumber(l.confidence)
        << "}\n";
    }
  }
  if (!any) o << " {}\n";
  return o.str();
}

void SaveLandmarkMap(const LandmarkMap& m, const std::string& path) {
  WriteFileAtomically(path, LandmarkMapToYaml(m));
}

LandmarkMap ParseLandmarkMap(const std::string& text, const std::string& name) {
  const YamlField root = YamlField::LoadString(text, name);
  root.CheckKeys({"schema_version", "frame", "containers"});
  const YamlField version = root["schema_version"];
  if (version.AsInt() > kSemanticSchemaVersion || version.AsInt() < 1) {
    version.Fail("unsupported semantic schema version " + std::to_string(version.AsInt()) +
                 " (this semloc reads 1)");
  }
  if (root.GetString("frame", "map") != "map")
    root["frame"].Fail("landmarks must be in the map frame");
  LandmarkMap m;
  std::set<int> ids;
  const YamlField containers = root["containers"];
  if (!containers.IsMap()) containers.Fail("expected a mapping of class name to landmarks");
  for (const auto& kv : containers.node()) {
    const std::string cls_name = kv.first.as<std::string>();
    const YamlField list(containers.file(), kv.second, "containers." + cls_name);
    const auto cls = ObjectClassFromName(cls_name);
    if (!cls) list.Fail("unknown class '" + cls_name + "' (known: " + ObjectClassNames() + ")");
    for (size_t i = 0; i < list.Size(); ++i) {
      const YamlField f = list.At(i);
      f.CheckKeys({"id", "centroid", "yaw_rad", "extent_m", "observations", "confidence"});
      Landmark l;
      l.cls = *cls;
      l.id = static_cast<int>(f["id"].AsInt());
      if (l.id < 0 || !ids.insert(l.id).second) f["id"].Fail("ids must be unique and >= 0");
      const auto c = f["centroid"].AsDoubles(2);
      l.centroid = {c[0], c[1]};
      l.yaw_rad = f.GetDouble("yaw_rad", 0.0);
      if (f.Has("extent_m")) {
        const auto e = f["extent_m"].AsDoubles(2);
        if (e[0] < 0 || e[1] < 0) f["extent_m"].Fail("extents must not be negative");
        l.length_m = e[0];
        l.width_m = e[1];
      }
      l.observations = static_cast<int>(f.GetInt("observations", 1));
      if (l.observations < 0) f["observations"].Fail("must not be negative");
      l.confidence = f.GetDouble("confidence", 1.0);
      if (l.confidence < 0 || l.confidence > 1) f["confidence"].Fail("must be in [0, 1]");
      m.Add(l);
    }
  }
  return m;
}

LandmarkMap LoadLandmarkMap(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open semantic map");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseLandmarkMap(ss.str(), path);
}

LandmarkMap LandmarksFromWorld(const World& world) {
  LandmarkMap m;
  for (const WorldObject& o : world.objects) {
    if (o.dynamic || ObjectClassIsDynamic(o.cls)) continue;
    const Polygon f = ObjectFootprint(o);
    Landmark l;
    l.id = -1;
    l.cls = o.cls;
    for (const Vec2& v : f) l.centroid = l.centroid + v * (1.0 / static_cast<double>(f.size()));
    l.yaw_rad = o.pose.yaw_rad;
    l.length_m = (f[1] - f[0]).Norm();
    l.width_m = (f[2] - f[1]).Norm();
    l.observations = 1;
    l.confidence = 1.0;
    m.Add(l);
  }
  return m;
}

}  // namespace semloc
