// rigtransfer-make-sample-markers: regenerates tests/data/markers/*.json from the sample characters.
//
// The samples share one Biped skeleton, frame and proportions, so every landmark is defined by a rule
// over joint positions that is evaluated on the source and on the target separately (each with its own
// skeleton and welded surface):
//   extreme(J, d, r): among the vertices within r of joint J, the one furthest along direction d;
//   ray(J, d):        the first surface hit of the ray from joint J along d (nearest corner of the hit face;
//                     where the two corners' offsets from their hits disagree across the ray by more than
//                     0.07, the nearby pair that agrees best, see consistentPair).
// Landmarks whose rule lands on geometry that differs in kind are left out for that pair (a target
// whose legs are merged into a skirt gets no inner-leg markers; its knees/feet are the skirt front/hem).
//
// The horses (issue 12) get their own rules over the Horse skeleton (horseRules), the same two kinds.
//
// usage: rigtransfer-make-sample-markers SAMPLES_DIR OUT_DIR
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <functional>
#include <iostream>
#include <limits>
#include <optional>
#include <tuple>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"

namespace {

struct Body {
    rt::Character ch;
    rt::TriMesh mesh;
};

Body load(const std::string& path) {
    Body b;
    b.ch = rt::loadCharacter(path);
    b.mesh = rt::weldSurface(b.ch).mesh;
    return b;
}

Eigen::Vector3d joint(const Body& b, const std::string& name) {
    const int j = b.ch.skeleton.find(name);
    if (j < 0) throw std::runtime_error("no joint " + name);
    return b.ch.skeleton.joints[j].globalBind.block<3, 1>(0, 3);
}

std::optional<int> extreme(const Body& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d, double r) {
    int best = -1;
    double bestS = -std::numeric_limits<double>::infinity();
    for (int v = 0; v < b.mesh.vertexCount(); ++v) {
        const Eigen::Vector3d p = b.mesh.V.row(v);
        if ((p - c).norm() > r) continue;
        const double s = p.dot(d.normalized());
        if (s > bestS) {
            bestS = s;
            best = v;
        }
    }
    if (best < 0) return std::nullopt;
    return best;
}

// Like extreme, but among the vertices within r of the segment [a, b] (keeps to the hand, not the hip).
std::optional<int> extremeNearSegment(const Body& body, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      const Eigen::Vector3d& d, double r) {
    int best = -1;
    double bestS = -std::numeric_limits<double>::infinity();
    const Eigen::Vector3d ab = b - a;
    for (int v = 0; v < body.mesh.vertexCount(); ++v) {
        const Eigen::Vector3d p = body.mesh.V.row(v);
        const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.5);
        if ((a + t * ab - p).norm() > r) continue;
        const double s = p.dot(d.normalized());
        if (s > bestS) {
            bestS = s;
            best = v;
        }
    }
    if (best < 0) return std::nullopt;
    return best;
}

struct Hit {
    int vertex = -1;        ///< nearest corner of the hit face
    Eigen::Vector3d point;  ///< the hit itself
};

// The first surface hit of the ray from o along dir.
std::optional<Hit> rayHit(const Body& b, const Eigen::Vector3d& o, const Eigen::Vector3d& dir) {
    const Eigen::Vector3d d = dir.normalized();
    double bestT = std::numeric_limits<double>::infinity();
    Hit best;
    for (int f = 0; f < b.mesh.faceCount(); ++f) {
        const Eigen::Vector3d a = b.mesh.V.row(b.mesh.F(f, 0)), e1 = Eigen::Vector3d(b.mesh.V.row(b.mesh.F(f, 1))) - a,
                              e2 = Eigen::Vector3d(b.mesh.V.row(b.mesh.F(f, 2))) - a;
        const Eigen::Vector3d p = d.cross(e2);
        const double det = e1.dot(p);
        if (std::abs(det) < 1e-14) continue;
        const Eigen::Vector3d s = o - a;
        const double u = s.dot(p) / det;
        if (u < 0 || u > 1) continue;
        const Eigen::Vector3d q = s.cross(e1);
        const double v = d.dot(q) / det;
        if (v < 0 || u + v > 1) continue;
        const double t = e2.dot(q) / det;
        if (t <= 1e-9 || t >= bestT) continue;
        bestT = t;
        best.point = o + t * d;
        double bd = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 3; ++k) {
            const double dd = (Eigen::Vector3d(b.mesh.V.row(b.mesh.F(f, k))) - best.point).norm();
            if (dd < bd) {
                bd = dd;
                best.vertex = b.mesh.F(f, k);
            }
        }
    }
    if (best.vertex < 0) return std::nullopt;
    return best;
}

// On coarse meshes the nearest corners of the two hits may lie on different sides of the landmark (a skirt
// with vertex rings 0.12 above and 0.13 below the knee, against a vertex at the knee on the source): the pair
// would then say the surfaces differ where they do not. When the corners' offsets from their own hits
// disagree across the ray by more than `tolerance`, pick instead, among the vertices within `radius` of each
// hit and within `depth` of it along the ray (either side), the pair whose offsets agree best across the ray,
// preferring vertices near the hits. Depth is not compared: along the ray the hits differ by the bodies' real
// difference (a skirt in front of the knee); the chosen vertices may also lie up to `depth` behind the hits.
std::pair<int, int> consistentPair(const Body& s, const Hit& hs, const Body& t, const Hit& ht, const Eigen::Vector3d& d) {
    constexpr double radius = 0.2, depth = 0.1, nearWeight = 0.3, tolerance = 0.07;
    const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - d * d.transpose();
    const auto offset = [](const Body& b, int v, const Hit& h) { return Eigen::Vector3d(Eigen::Vector3d(b.mesh.V.row(v)) - h.point); };
    std::pair<int, int> best{hs.vertex, ht.vertex};
    if ((across * (offset(s, hs.vertex, hs) - offset(t, ht.vertex, ht))).norm() <= tolerance) return best;
    const auto near = [&](const Body& b, const Hit& h) {
        std::vector<int> out;
        for (int v = 0; v < b.mesh.vertexCount(); ++v) {
            const Eigen::Vector3d o = offset(b, v, h);
            if (o.norm() <= radius && std::abs(o.dot(d)) <= depth) out.push_back(v);
        }
        return out;
    };
    double bestScore = std::numeric_limits<double>::infinity();
    for (int a : near(s, hs))
        for (int b : near(t, ht)) {
            const Eigen::Vector3d os = offset(s, a, hs), ot = offset(t, b, ht);
            const double score =
                (across * (os - ot)).norm() + nearWeight * std::max((across * os).norm(), (across * ot).norm());
            if (score < bestScore) {
                bestScore = score;
                best = {a, b};
            }
        }
    return best;
}

struct Ray {
    Eigen::Vector3d origin, direction;
};

struct Rule {
    std::string name;
    std::function<std::optional<int>(const Body&)> pick;  ///< a feature vertex (extremes), or
    std::function<Ray(const Body&)> ray = nullptr;         ///< a ray from the joints (pairs made consistent)
    bool legsOnly = false;  ///< only where the target has separate legs
};

std::vector<Rule> rules() {
    using V = Eigen::Vector3d;
    std::vector<Rule> r;
    auto side = [](const std::string& s) { return s == "L" ? 1.0 : -1.0; };  // *_L is at +X
    r.push_back({"head_top", [](const Body& b) { return extreme(b, joint(b, "head"), V::UnitY(), 1.0); }});
    // Face and back of the head: rays from between the neck and head joints (the head's middle).
    auto headCentre = [](const Body& b) {
        const V n = joint(b, "neck"), h = joint(b, "head");
        return V(0, 0.3 * n.y() + 0.7 * h.y(), h.z());
    };
    r.push_back({"face", nullptr, [headCentre](const Body& b) { return Ray{headCentre(b), V::UnitZ()}; }});
    r.push_back({"head_back", nullptr, [headCentre](const Body& b) { return Ray{headCentre(b), -V::UnitZ()}; }});
    r.push_back({"chest", nullptr, [](const Body& b) { return Ray{joint(b, "chest"), V::UnitZ()}; }});
    r.push_back({"back", nullptr, [](const Body& b) { return Ray{joint(b, "chest"), -V::UnitZ()}; }});
    r.push_back({"belly", nullptr, [](const Body& b) { return Ray{joint(b, "spine"), V::UnitZ()}; }});
    r.push_back({"lower_back", nullptr, [](const Body& b) { return Ray{joint(b, "spine"), -V::UnitZ()}; }});
    for (std::string s : {"L", "R"}) {
        const double x = side(s);
        r.push_back({"shoulder_" + s, nullptr, [s](const Body& b) { return Ray{joint(b, "arm_" + s), V::UnitY()}; }});
        r.push_back({"elbow_" + s, nullptr, [s](const Body& b) { return Ray{joint(b, "forearm_" + s), -V::UnitZ()}; }});
        r.push_back({"hand_" + s, nullptr, [s](const Body& b) { return Ray{joint(b, "hand_" + s), V::UnitY()}; }});
        r.push_back({"fingertip_" + s, [s](const Body& b) {
                         const V h = joint(b, "hand_" + s), t = joint(b, "fingertip_" + s);
                         return extremeNearSegment(b, h, t, t - h, 0.12);
                     }});
        r.push_back({"hip_" + s, nullptr, [s, x](const Body& b) { return Ray{joint(b, "thigh_" + s), V(x, 0, 0)}; }});
        r.push_back({"knee_" + s, nullptr, [s](const Body& b) { return Ray{joint(b, "leg_" + s), V::UnitZ()}; }});
        r.push_back({"toe_" + s, [s](const Body& b) {
                         const V f = joint(b, "foot_" + s);
                         return extreme(b, f, V(0, -0.3, 1), 0.6);
                     }});
        r.push_back({"heel_" + s, [s](const Body& b) {
                         const V f = joint(b, "foot_" + s);
                         return extreme(b, f, V(0, -1, -1), 0.4);
                     }});
        r.push_back({"knee_back_" + s, nullptr, [s](const Body& b) { return Ray{joint(b, "leg_" + s), -V::UnitZ()}; }, true});
    }
    return r;
}

// The horse (0 A.D. Horse skeleton: l_*/r_* at ±X, faces +Z, Y up): the same two kinds of rule over its own
// joints, about as many landmarks as the Biped's. Radii are in the samples' units (a horse is 5.5 tall).
std::vector<Rule> horseRules() {
    using V = Eigen::Vector3d;
    std::vector<Rule> r;
    r.push_back({"muzzle", [](const Body& b) { return extreme(b, joint(b, "head"), V::UnitZ(), 1.6); }});
    r.push_back({"poll", nullptr, [](const Body& b) { return Ray{joint(b, "head"), V::UnitY()}; }});
    r.push_back({"throat", nullptr, [](const Body& b) { return Ray{joint(b, "neck1"), -V::UnitY()}; }});
    r.push_back({"crest", nullptr, [](const Body& b) { return Ray{joint(b, "neck1"), V::UnitY()}; }});
    r.push_back({"withers", nullptr, [](const Body& b) { return Ray{joint(b, "spine2"), V::UnitY()}; }});
    r.push_back({"breast", nullptr, [](const Body& b) { return Ray{joint(b, "neck"), V::UnitZ()}; }});
    r.push_back({"back", nullptr, [](const Body& b) { return Ray{joint(b, "spine1"), V::UnitY()}; }});
    r.push_back({"belly", nullptr, [](const Body& b) { return Ray{joint(b, "spine1"), -V::UnitY()}; }});
    r.push_back({"croup", nullptr, [](const Body& b) { return Ray{joint(b, "spine"), V::UnitY()}; }});
    r.push_back({"tail_tip", [](const Body& b) { return extreme(b, joint(b, "tail7"), -V::UnitY(), 1.0); }});
    for (std::string s : {"l", "r"}) {
        const double x = s == "l" ? 1.0 : -1.0;
        // The ears are 0.35 apart: keep to the own side.
        r.push_back({"ear_" + s, [s, x](const Body& b) { return extreme(b, joint(b, s + "_ear"), V(0.4 * x, 1, 0), 0.3); }});
        r.push_back({"shoulder_" + s, nullptr, [s, x](const Body& b) { return Ray{joint(b, s + "_upperarm"), V(x, 0, 0)}; }});
        r.push_back({"front_knee_" + s, nullptr, [s](const Body& b) { return Ray{joint(b, s + "_forearm"), V::UnitZ()}; }});
        r.push_back({"front_hoof_" + s, [s](const Body& b) { return extreme(b, joint(b, s + "_hoof"), V(0, -0.3, 1), 0.5); }});
        r.push_back({"front_heel_" + s, [s](const Body& b) { return extreme(b, joint(b, s + "_hoof"), V(0, -1, -1), 0.5); }});
        r.push_back({"hip_" + s, nullptr, [s, x](const Body& b) { return Ray{joint(b, s + "_thigh"), V(x, 0, 0)}; }});
        r.push_back({"stifle_" + s, nullptr, [s](const Body& b) { return Ray{joint(b, s + "_leg"), V::UnitZ()}; }});
        r.push_back({"hock_" + s, nullptr, [s](const Body& b) { return Ray{joint(b, s + "_shin"), -V::UnitZ()}; }});
        r.push_back({"hind_hoof_" + s, [s](const Body& b) { return extreme(b, joint(b, s + "_hoof_back"), V(0, -0.3, 1), 0.5); }});
    }
    return r;
}

void make(const std::string& dir, const std::string& out, const std::string& src, const std::string& tgt,
          bool targetHasLegs, bool horse = false) {
    const Body s = load(dir + "/" + src + ".gltf"), t = load(dir + "/" + tgt + ".gltf");
    rt::MarkerSet set;
    for (const Rule& rule : horse ? horseRules() : rules()) {
        if (rule.legsOnly && !targetHasLegs) continue;
        std::optional<int> a, b;
        if (rule.pick) {
            a = rule.pick(s);
            b = rule.pick(t);
        } else {
            const Ray rs = rule.ray(s), rtg = rule.ray(t);
            const auto hs = rayHit(s, rs.origin, rs.direction), ht = rayHit(t, rtg.origin, rtg.direction);
            if (hs && ht) std::tie(a, b) = consistentPair(s, *hs, t, *ht, rs.direction.normalized());
        }
        if (!a || !b) {
            std::cerr << src << "->" << tgt << ": no vertex for " << rule.name << ", left out\n";
            continue;
        }
        rt::MarkerPair p;
        p.name = rule.name;
        p.source = *a;
        p.target = *b;
        p.sourcePosition = s.mesh.V.row(*a);
        p.targetPosition = t.mesh.V.row(*b);
        set.pairs.push_back(p);
        std::printf("%-14s src %4d (%6.3f %6.3f %6.3f)  tgt %4d (%6.3f %6.3f %6.3f)  |d| %.3f\n", rule.name.c_str(), *a,
                    p.sourcePosition.x(), p.sourcePosition.y(), p.sourcePosition.z(), *b, p.targetPosition.x(),
                    p.targetPosition.y(), p.targetPosition.z(), (p.sourcePosition - p.targetPosition).norm());
    }
    rt::MarkerFileInfo info;
    info.source = src + ".gltf";
    info.target = tgt + ".gltf";
    info.comment = std::string("generated by rigtransfer-make-sample-markers (bench/make_sample_markers.cpp) from joint-based ") +
                   (horse ? "landmark rules over the Horse skeleton (horseRules: rays from joints and extreme vertices near "
                            "them, evaluated on each horse's own artist skeleton and surface)"
                          : "landmark rules") +
                   "; indices are welded-surface vertices";
    rt::saveMarkers(set, out + "/" + src + "_to_" + tgt + ".json", info);
    std::printf("%s -> %s: %d pairs\n", src.c_str(), tgt.c_str(), set.size());
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: rigtransfer-make-sample-markers SAMPLES_DIR OUT_DIR\n";
        return 64;
    }
    try {
        make(argv[1], argv[2], "m_naked", "m_naked", true);
        make(argv[1], argv[2], "m_naked", "f_dress", false);
        make(argv[1], argv[2], "m_naked", "m_robe", false);
        // Issue 12: the real pairs with an artist reference, and every sample onto itself (invariance).
        make(argv[1], argv[2], "m_naked", "f_armor_dress", false);
        make(argv[1], argv[2], "m_naked", "m_hero_tunic", true);
        make(argv[1], argv[2], "m_naked", "m_pants", true);
        for (const char* n : {"f_dress", "m_robe", "f_armor_dress"}) make(argv[1], argv[2], n, n, false);
        for (const char* n : {"m_hero_tunic", "m_pants"}) make(argv[1], argv[2], n, n, true);
        make(argv[1], argv[2], "horse_celtic", "horse_celtic", true, true);
        make(argv[1], argv[2], "horse_tessalian", "horse_tessalian", true, true);
        make(argv[1], argv[2], "horse_celtic", "horse_tessalian", true, true);
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
