// rt_pose_dump FILE [REQUESTS.json]: what RigTransfer's importer (Assimp underneath) reads from FILE, as JSON,
// for the export round-trip test (tests/cli/export_roundtrip.py): joints, clips with durations and key times,
// meshes with material and texture, rest positions, and skinned positions at the requested clip times
// ({"clips": {"walk": [0.0, 0.5]}}; times in seconds).
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/mesh/skinning.h"

using nlohmann::json;

namespace {

json positions(const rt::Character& ch, const std::vector<Eigen::MatrixX3d>& posed) {
    json out = json::object();
    for (size_t m = 0; m < ch.meshes.size(); ++m) {
        json rows = json::array();
        for (Eigen::Index v = 0; v < posed[m].rows(); ++v)
            rows.push_back({posed[m](v, 0), posed[m](v, 1), posed[m](v, 2)});
        out[ch.meshes[m].name] = rows;
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::cerr << "usage: rt_pose_dump FILE [REQUESTS.json]\n";
        return 64;
    }
    try {
        const rt::Character ch = rt::loadCharacter(argv[1]);
        json requests = json::object();
        if (argc > 2) requests = json::parse(std::ifstream(argv[2]));
        json out;
        out["warnings"] = ch.warnings;
        out["joints"] = json::array();
        for (const auto& j : ch.skeleton.joints)
            out["joints"].push_back(
                {{"name", j.name}, {"parent", j.parent >= 0 ? ch.skeleton.joints[j.parent].name : ""}});
        out["clips"] = json::array();
        for (const auto& a : ch.animations) {
            std::set<double> times;
            json tracked = json::array();
            for (const auto& t : a.tracks) {
                for (const auto& k : t.rotation) times.insert(k.time);
                if (t.joint >= 0) tracked.push_back(ch.skeleton.joints[t.joint].name);
            }
            out["clips"].push_back({{"name", a.name},
                                    {"duration", a.duration},
                                    {"keyTimes", std::vector<double>(times.begin(), times.end())},
                                    {"trackedJoints", tracked}});
        }
        out["meshes"] = json::array();
        for (const auto& m : ch.meshes) {
            const rt::Material* mat = m.material >= 0 && m.material < static_cast<int>(ch.materials.size())
                                          ? &ch.materials[m.material]
                                          : nullptr;
            out["meshes"].push_back({{"name", m.name},
                                     {"vertices", m.vertexCount()},
                                     {"skinned", !m.skin.isEmpty()},
                                     {"material", mat ? mat->name : ""},
                                     {"texture", mat ? mat->baseColorTexture : ""}});
        }
        out["diagonal"] = ch.bounds().diagonal().norm();
        out["rest"] = positions(ch, rt::poseCharacter(ch, -1, 0));
        out["posed"] = json::object();
        if (requests.contains("clips"))
            for (const auto& [clip, times] : requests["clips"].items()) {
                const int c = ch.findAnimation(clip);
                if (c < 0) continue;
                for (const auto& t : times)
                    out["posed"][clip][json(t).dump()] = positions(ch, rt::poseCharacter(ch, c, t.get<double>()));
            }
        std::cout << out.dump() << "\n";
        return 0;
    } catch (const rt::InputError& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 2;
    }
}
