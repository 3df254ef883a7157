// Issue 12's test set (see test_set.h). Axes of both skeletons: the character faces +Z, its left (*_L, l_*)
// is +X, Y is up. Signs, checked on the samples: about +Z the left arm rises (the right one about −Z); about
// +X a knee bends (the shin swings back), the spine bends forward, a horse's leg swings back and its neck and
// tail go down/back; about +Y the head turns to the character's left.
#include "tools/test_set.h"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/rig/joint_renaming.h"
#include "core/evaluation/target_maker.h"

namespace rt::tools {

namespace {

using V = Eigen::Vector3d;
using Factors = std::vector<std::pair<std::string, double>>;

std::vector<JointTurn> both(const std::string& left, const std::string& right, const V& axis, double leftDegrees,
                            double rightDegrees) {
    return {{left, axis, leftDegrees}, {right, axis, rightDegrees}};
}

std::vector<JointTurn> operator+(std::vector<JointTurn> a, const std::vector<JointTurn>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

Factors scaled(const std::vector<std::string>& joints, double f) {
    Factors out;
    for (const auto& j : joints) out.emplace_back(j, f);
    return out;
}

// The Biped's turns (0 A.D. names).
std::vector<JointTurn> armsRaised(double deg) { return both("arm_L", "arm_R", V::UnitZ(), deg, -deg); }
std::vector<JointTurn> armsForward(double deg) { return both("arm_L", "arm_R", V::UnitX(), -deg, -deg); }
std::vector<JointTurn> legsApart(double deg) { return both("thigh_L", "thigh_R", V::UnitZ(), deg, -deg); }
std::vector<JointTurn> kneeBent(double deg) { return {{"leg_L", V::UnitX(), deg}}; }
std::vector<JointTurn> spineForward(double deg) {  // spread over the three spine joints
    return {{"spine", V::UnitX(), deg / 3}, {"spine1", V::UnitX(), deg / 3}, {"chest", V::UnitX(), deg / 3}};
}
std::vector<JointTurn> headTurned(double deg) { return {{"head", V::UnitY(), deg}}; }
// Proportions: the factor applies to the bone ending at the named joint.
const std::vector<std::string> kBipedArms = {"forearm_L", "forearm_R", "hand_L", "hand_R"};
const std::vector<std::string> kBipedLegs = {"leg_L", "leg_R", "foot_L", "foot_R"};
const std::vector<std::string> kBipedTorso = {"spine1", "chest"};
// The horse's.
const std::vector<std::string> kHorseLegs = {"l_arm", "l_forearm", "l_hand", "r_arm", "r_forearm", "r_hand",
                                             "l_leg", "l_shin",    "l_foot", "r_leg", "r_shin",    "r_foot"};
const std::vector<std::string> kHorseNeck = {"neck1", "neck2", "head"};

Factors bipedProportions(double f) {
    Factors out = scaled(kBipedArms, f), legs = scaled(kBipedLegs, f), torso = scaled(kBipedTorso, f);
    out.insert(out.end(), legs.begin(), legs.end());
    out.insert(out.end(), torso.begin(), torso.end());
    return out;
}

Factors horseProportions(double f) {
    Factors out = scaled(kHorseLegs, f), neck = scaled(kHorseNeck, f);
    out.insert(out.end(), neck.begin(), neck.end());
    return out;
}

class SetWriter {
public:
    SetWriter(std::string samples, std::string markers, std::string out)
        : m_samples(std::move(samples)), m_markers(std::move(markers)), m_out(std::move(out)) {}

    const Character& sample(const std::string& name) {
        auto it = m_loaded.find(name);
        if (it == m_loaded.end()) it = m_loaded.emplace(name, loadCharacter(m_samples + "/" + name + ".gltf")).first;
        return it->second;
    }

    /// The committed marker file SOURCE_to_TARGET.json on the two samples' welded surfaces.
    MarkerSet markers(const std::string& source, const std::string& target) {
        return loadMarkers(markerFile(source, target), weldSurface(sample(source)).mesh,
                           weldSurface(sample(target)).mesh);
    }

    std::string markerFile(const std::string& source, const std::string& target) const {
        return m_markers + "/" + source + "_to_" + target + ".json";
    }

    /// A committed pair: source sample onto the target sample's OBJ, its glTF the reference.
    void committed(const std::string& group, const std::string& source, const std::string& target,
                   const std::string& how) {
        const std::string name = source == target ? target + "_self" : target;
        m_cases.push_back({name, group, m_samples + "/" + source + ".gltf", m_samples + "/" + target + ".obj",
                           m_samples + "/" + target + ".gltf", markerFile(source, target), how, ""});
    }

    /// A generated target: `moved` is the reference, its static copy the target; `markers` (target side moved
    /// along) are resolved against the written OBJ as it loads again.
    void generated(const std::string& group, const std::string& source, const std::string& name, const Character& moved,
                   const MarkerSet& markers, const std::string& how) {
        generatedFrom(group, source, m_samples + "/" + source + ".gltf", name, moved, markers, how);
    }
    /// The same from a source that is not a sample (`sourceName`, its file `sourcePath`).
    void generatedFrom(const std::string& group, const std::string& sourceName, const std::string& sourcePath,
                       const std::string& name, const Character& moved, const MarkerSet& markers, const std::string& how) {
        const std::string gltf = m_out + "/" + name + ".gltf", obj = m_out + "/" + name + ".obj";
        saveCharacter(moved, gltf);
        saveCharacter(staticCharacter(moved), obj);
        const WeldedSurface target = weldSurface(loadCharacter(obj));
        addCase(name, group, sourceName, sourcePath, obj, gltf, snapMarkerTargets(markers, target.mesh), how);
    }

    /// Writes OUT/SOURCE_to_NAME.json (`sourceName`: the source's name in it) and adds the case.
    void addCase(const std::string& name, const std::string& group, const std::string& sourceName,
                 const std::string& sourcePath, const std::string& obj, const std::string& gltf, const MarkerSet& m,
                 const std::string& how) {
        MarkerFileInfo info;
        info.source = sourceName + ".gltf";
        info.target = name + ".obj";
        info.comment = "generated by rigtransfer-make-targets --set (tools/test_set.cpp): " + how;
        const std::string markerPath = m_out + "/" + sourceName + "_to_" + name + ".json";
        saveMarkers(m, markerPath, info);
        m_cases.push_back({name, group, sourcePath, obj, gltf, markerPath, how, ""});
        std::cout << "wrote " << name << ": " << how << "\n";
    }

    /// Re-posed by its own rig; markers moved with the mesh.
    void reposed(const std::string& group, const std::string& source, const std::string& target, const std::string& tag,
                 const std::vector<JointTurn>& turns, const std::string& how) {
        const Character moved = reposeCharacter(sample(target), turns);
        generated(group, source, target + "_" + tag, moved,
                  moveMarkerTargets(markers(source, target), weldSurface(moved).mesh), how);
    }

    void rescaled(const std::string& group, const std::string& source, const std::string& target,
                  const std::string& tag, const Factors& factors, const std::string& how) {
        const Character moved = rescaleBones(sample(target), factors);
        generated(group, source, target + "_" + tag, moved,
                  moveMarkerTargets(markers(source, target), weldSurface(moved).mesh), how);
    }

    /// The whole target under a similarity (a multiple of its own diagonal for the move).
    void transformed(const std::string& source, const std::string& target, const std::string& tag, double scale,
                     const V& axis, double degrees, const V& moveByDiagonal, const std::string& how) {
        const Character& ch = sample(target);
        const double diag = ch.bounds().diagonal().norm();
        const Character moved =
            transformCharacter(ch, similarityTransform(scale, axis, degrees, moveByDiagonal * diag));
        generated("invariance", source, target + "_" + tag, moved,
                  moveMarkerTargets(markers(source, target), weldSurface(moved).mesh), how);
    }

    /// Split into two meshes; positions do not move, the markers keep theirs.
    void split(const std::string& source, const std::string& target, const std::string& tag,
               const std::vector<std::string>& partRoots, bool ownSideWeights, const std::string& how) {
        generated("multi-part", source, target + "_" + tag, splitCharacter(sample(target), partRoots, ownSideWeights),
                  markers(source, target), how);
    }

    /// Clothes over a body (point 4's layered characters): the sample `layer` (an outfit with its artist's rig)
    /// added over the sample `base` as a second mesh, both artists' weights the reference; the committed
    /// SOURCE_to_LAYER markers (the outfit's surface is what a user clicks), snapped by position.
    void layered(const std::string& source, const std::string& base, const std::string& layer, const std::string& how) {
        generated("multi-part", source, layer + "_over_" + base, layerCharacters(sample(base), sample(layer)),
                  markers(source, layer), how);
    }

    /// A character of touching parts onto its own OBJ (point 5 with point 4): the sample split as split()
    /// with own-side weights (so the seam's copies differ) is the source and the reference; the committed
    /// NAME_to_NAME markers, both sides snapped onto the split character by position.
    void partsSelf(const std::string& target, const std::vector<std::string>& partRoots, const std::string& how) {
        const std::string name = target + "_parts_self";
        const Character parts = splitCharacter(sample(target), partRoots, true);
        const std::string gltf = m_out + "/" + name + ".gltf", obj = m_out + "/" + name + ".obj";
        saveCharacter(parts, gltf);
        saveCharacter(staticCharacter(parts), obj);
        const WeldedSurface source = weldSurface(loadCharacter(gltf)), own = weldSurface(loadCharacter(obj));
        addCase(name, "invariance", name, gltf, obj, gltf,
                snapMarkerSources(snapMarkerTargets(markers(target, target), own.mesh), source.mesh), how);
    }

    /// A character of touching parts onto itself re-posed by its own rig (point 4 across a pose change): the
    /// sample split as split() with own-side weights is the source (OUT/NAME_parts_rig.gltf), the same rig
    /// re-posed the reference, so each part must read its weights from its own part of the source while
    /// the seam's copies move apart. The committed NAME_to_NAME markers, snapped onto the parts by position
    /// and moved along with the target. (Until session 20 the set had the unsplit sample as the source onto
    /// the parts' OBJ, with own-side weights as the reference: the same input as the `_split` case with
    /// another answer, which no transfer can meet; docs/quality.md, issue 12 session 20.)
    void partsReposed(const std::string& target, const std::vector<std::string>& partRoots,
                      const std::vector<JointTurn>& turns, const std::string& how) {
        const Character parts = splitCharacter(sample(target), partRoots, true);
        const std::string sourcePath = written(parts, target + "_parts_rig");
        const WeldedSurface source = weldSurface(loadCharacter(sourcePath)), own = weldSurface(parts);
        const Character moved = reposeCharacter(parts, turns);
        MarkerSet m = snapMarkerSources(snapMarkerTargets(markers(target, target), own.mesh), source.mesh);
        // Through the original vertices: parts that touch weld apart, parts moved apart weld by position, so
        // the two welded surfaces number their vertices differently.
        const WeldedSurface movedWeld = weldSurface(moved);
        for (MarkerPair& p : m.pairs)
            p.targetPosition = movedWeld.mesh.V.row(movedWeld.weldedOf[own.originalOf[p.target]]).transpose();
        generatedFrom("multi-part", target + "_parts_rig", sourcePath, target + "_parts_reposed", moved, m, how);
    }

    /// A character of parts onto another character cut into parts at the same joints (point 4 between two
    /// bodies): the source sample split with own-side weights (OUT/SOURCE_parts_rig.gltf, written by
    /// partsReposed first) onto the target sample split alike, whose own-side rig is the reference; the
    /// committed SOURCE_to_TARGET markers snapped onto both by position. The two are cut where each artist's
    /// weights put the seam, so the pieces meet at other places.
    void partsOnto(const std::string& source, const std::string& target, const std::vector<std::string>& partRoots,
                   const std::string& how) {
        const std::string sourcePath = m_out + "/" + source + "_parts_rig.gltf";
        const WeldedSurface sourceParts = weldSurface(loadCharacter(sourcePath));
        generatedFrom("multi-part", source + "_parts_rig", sourcePath, target + "_parts",
                      splitCharacter(sample(target), partRoots, true),
                      snapMarkerSources(markers(source, target), sourceParts.mesh), how);
    }

    /// `character` written as OUT/NAME.gltf; its path.
    std::string written(const Character& character, const std::string& name) {
        const std::string path = m_out + "/" + name + ".gltf";
        saveCharacter(character, path);
        return path;
    }

    /// The sample's glTF with its joints renamed into `style` (renameJoints) as OUT/NAME_STYLE.gltf: only the
    /// joint nodes' names change in the file's text, so everything else loads exactly as the sample does (a
    /// character written anew rounds the bind poses of unweighted joints to float, 6e-8, which shows in the
    /// joint mean). Checked by loading it again.
    std::string renamedSample(const std::string& name, NamingStyle style) {
        const std::string from = m_samples + "/" + name + ".gltf";
        std::ifstream in(from, std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        if (!in) throw InputError(from, "cannot read");
        std::string json = text.str();
        const Character& original = sample(name);
        const Character renamed = renameJoints(original, style);
        std::vector<std::pair<size_t, int>> at;  // where each joint's node name is, in the original text
        for (int j = 0; j < original.skeleton.jointCount(); ++j) {
            const std::string key = "\"name\":\"" + original.skeleton.joints[j].name + "\"";
            const size_t pos = json.find(key);
            if (pos == std::string::npos || json.find(key, pos + 1) != std::string::npos)
                throw InputError(from, "joint '" + original.skeleton.joints[j].name + "' is not named exactly once");
            at.emplace_back(pos, j);
        }
        std::sort(at.rbegin(), at.rend());  // from the end, so earlier positions stay valid
        for (const auto& [pos, j] : at)
            json.replace(pos, original.skeleton.joints[j].name.size() + 9,
                         "\"name\":\"" + renamed.skeleton.joints[j].name + "\"");
        const std::string path = m_out + "/" + name + "_" + namingStyleName(style) + ".gltf";
        std::ofstream out(path, std::ios::binary);
        out << json;
        out.close();
        if (!out) throw InputError(path, "write failed");
        const Character back = loadCharacter(path);
        bool same =
            back.skeleton.jointCount() == renamed.skeleton.jointCount() && back.meshes.size() == original.meshes.size();
        for (int j = 0; same && j < back.skeleton.jointCount(); ++j)
            same = back.skeleton.joints[j].name == renamed.skeleton.joints[j].name &&
                   back.skeleton.joints[j].globalBind == original.skeleton.joints[j].globalBind;
        for (size_t m = 0; same && m < back.meshes.size(); ++m)
            same = back.meshes[m].V == original.meshes[m].V && back.meshes[m].N == original.meshes[m].N;
        if (!same) throw InputError(path, "does not load as " + from + " renamed");
        return path;
    }

    /// The case `of` again with the source at `source` (renamed) and `reference` (renamed alike: evaluate
    /// matches joints by name) as OF_TAG.gltf; target and markers are `of`'s, its numbers the known answer.
    void renamed(const std::string& of, const std::string& tag, const std::string& source, const Character& reference,
                 const std::string& how) {
        renamedCase(of, tag, source, written(reference, of + "_" + tag), how);
    }
    /// The same with the reference already written.
    void renamedCase(const std::string& of, const std::string& tag, const std::string& source,
                     const std::string& reference, const std::string& how) {
        const auto it = std::find_if(m_cases.begin(), m_cases.end(), [&](const SetCase& c) { return c.name == of; });
        if (it == m_cases.end()) throw InputError(of, "no such case to rename");
        SetCase c = *it;
        c.name = of + "_" + tag;
        c.group = "naming";
        c.source = source;
        c.reference = reference;
        c.how = how;
        c.sameAs = of;
        m_cases.push_back(c);
        std::cout << "wrote " << c.name << ": " << how << "\n";
    }

    std::vector<SetCase> cases() const { return m_cases; }

    /// The other way round: the re-posed sample of case `of` (written before) is the source, the sample's own
    /// OBJ the target and its rig the reference (a source in another rest pose, as a T-posed game rig onto an
    /// A-posed body); the case's markers with their sides swapped, by position.
    void reversed(const std::string& group, const std::string& of, const std::string& sample, const std::string& how) {
        const auto it = std::find_if(m_cases.begin(), m_cases.end(), [&](const SetCase& c) { return c.name == of; });
        if (it == m_cases.end()) throw InputError(of, "no such case to reverse");
        MarkerSet m = loadMarkers(it->markers);
        for (MarkerPair& p : m.pairs) {
            std::swap(p.sourcePosition, p.targetPosition);
            p.source = p.target = -1;
        }
        const std::string source = it->reference;
        addCase(of + "_reversed", group, of, source, m_samples + "/" + sample + ".obj", m_samples + "/" + sample + ".gltf", m,
                how);
    }

private:
    std::string m_samples, m_markers, m_out;
    std::map<std::string, Character> m_loaded;
    std::vector<SetCase> m_cases;
};

void humanCases(SetWriter& w) {
    const std::vector<JointTurn> tpose = tPoseTurns(w.sample("m_naked"));
    const auto lowered = [](const std::vector<JointTurn>& level, double deg) { return level + armsRaised(-deg); };
    const std::string h = "human";
    w.reposed(h, "m_naked", "m_naked", "arms_up45", armsRaised(45), "arm_L/arm_R raised 45 deg in the frontal plane");
    w.reposed(h, "m_naked", "m_naked", "tpose", tpose,
              "T-pose: upper arms and forearms turned level (measured rest: upper arm 70 deg below level)");
    w.reposed(h, "m_naked", "m_naked", "arms_down60", lowered(tpose, 60),
              "arms 60 deg below level, straight (from the T-pose; the rest pose is 70 deg below, so lowering it "
              "by 60 would put the arms through the body)");
    w.reposed(h, "m_naked", "m_naked", "arms_fwd60", armsForward(60), "arm_L/arm_R swung 60 deg forward");
    w.reposed(h, "m_naked", "m_naked", "legs_apart30", legsApart(30), "thigh_L/thigh_R each 30 deg outward");
    w.reposed(h, "m_naked", "m_naked", "knee45", kneeBent(45), "left knee (leg_L) bent 45 deg");
    w.reposed(h, "m_naked", "m_naked", "spine_fwd30", spineForward(30), "spine, spine1, chest 10 deg forward each");
    w.reposed(h, "m_naked", "m_naked", "head45", headTurned(45), "head turned 45 deg to its left");
    w.reposed(h, "m_naked", "m_naked", "combo_a", armsRaised(45) + kneeBent(45) + headTurned(45),
              "arms raised 45 + left knee 45 + head 45");
    w.reposed(h, "m_naked", "m_naked", "combo_b", tpose + legsApart(30) + spineForward(30),
              "T-pose + legs apart 30 each + spine forward 30");
    w.rescaled(h, "m_naked", "m_naked", "prop07", bipedProportions(0.7),
               "upper arms, forearms, thighs, shins, spine1, chest x0.7");
    w.rescaled(h, "m_naked", "m_naked", "prop14", bipedProportions(1.4),
               "upper arms, forearms, thighs, shins, spine1, chest x1.4");
    for (const char* t : {"f_dress", "m_robe"}) {
        const std::string c = "human-clothed";
        w.reposed(c, "m_naked", t, "arms_up45", armsRaised(45),
                  "arm_L/arm_R raised 45 deg (sample markers moved along)");
        w.reposed(c, "m_naked", t, "tpose", tPoseTurns(w.sample(t)), "T-pose, measured on this sample's own arms");
        w.reposed(c, "m_naked", t, "spine_fwd30", spineForward(30), "spine, spine1, chest 10 deg forward each");
        w.rescaled(c, "m_naked", t, "prop07", bipedProportions(0.7), "arms, legs, torso bones x0.7");
        w.rescaled(c, "m_naked", t, "prop14", bipedProportions(1.4), "arms, legs, torso bones x1.4");
    }
    // The outfits added in session 15 in another rest pose too (session 20).
    for (const char* t : {"f_armor_dress", "m_hero_tunic", "m_pants"}) {
        const std::string c = "human-clothed";
        w.reposed(c, "m_naked", t, "arms_up45", armsRaised(45), "arm_L/arm_R raised 45 deg (sample markers moved along)");
        w.reposed(c, "m_naked", t, "legs_apart30", legsApart(30), "thigh_L/thigh_R each 30 deg outward");
    }
}

/// Issue 4's targets (rigtransfer-make-targets without --set, scripts/quality.sh), so the set shows that
/// they keep their numbers.
void issue4Cases(SetWriter& w) {
    for (const char* t : {"m_naked", "f_dress", "m_robe"}) {
        w.reposed("issue4", "m_naked", t, "reposed", standardReposeTurns(),
                  "issue 4: arms lowered 15 deg, legs apart 12 deg each");
        w.rescaled("issue4", "m_naked", t, "proportions", standardBoneFactors(), "issue 4: limb bones x0.85-1.25");
    }
}

void horseCases(SetWriter& w) {
    const std::string h = "horse", s = "horse_celtic";
    w.reposed(h, s, s, "front_fwd30", both("l_upperarm", "r_upperarm", V::UnitX(), -30, -30),
              "front legs swung 30 deg forward (l/r_upperarm)");
    w.reposed(h, s, s, "hind_back30", both("l_thigh", "r_thigh", V::UnitX(), 30, 30),
              "hind legs swung 30 deg back (l/r_thigh)");
    w.reposed(h, s, s, "neck_up30", {{"neck", V::UnitX(), -30}}, "neck raised 30 deg (at the neck joint)");
    w.reposed(h, s, s, "neck_down30", {{"neck", V::UnitX(), 30}}, "neck lowered 30 deg");
    w.reposed(h, s, s, "tail_up45", {{"tail_base", V::UnitX(), 45}}, "tail raised 45 deg (at tail_base)");
    w.rescaled(h, s, s, "prop07", horseProportions(0.7),
               "leg bones (3 per leg) and neck bones (neck1, neck2, head) x0.7");
    w.rescaled(h, s, s, "prop14", horseProportions(1.4),
               "leg bones (3 per leg) and neck bones (neck1, neck2, head) x1.4");
}

/// Sources in another rest pose (session 12): the re-posed cases the other way round.
void reversedCases(SetWriter& w) {
    const std::string g = "reversed";
    for (const char* tag : {"tpose", "arms_down60", "arms_fwd60", "legs_apart30", "combo_a", "combo_b"})
        w.reversed(g, std::string("m_naked_") + tag, "m_naked", std::string("m_naked_") + tag + " as the source onto m_naked.obj");
    for (const char* tag : {"front_fwd30", "tail_up45"})
        w.reversed(g, std::string("horse_celtic_") + tag, "horse_celtic",
                   std::string("horse_celtic_") + tag + " as the source onto horse_celtic.obj");
}

void invarianceCases(SetWriter& w) {
    for (const char* n : {"m_naked", "f_dress", "m_robe", "f_armor_dress", "m_hero_tunic", "m_pants", "horse_celtic",
                          "horse_tessalian"})
        w.committed("invariance", n, n, "the sample onto its own OBJ (markers NAME_to_NAME.json)");
    for (const char* n : {"m_naked", "horse_celtic"}) {
        w.transformed(n, n, "turn90", 1.0, V::UnitY(), 90, V::Zero(), "whole character turned 90 deg about Y");
        w.transformed(n, n, "turn137_moved", 1.0, V::UnitY(), 137, V(0.6, 0.1, -0.4),
                      "turned 137 deg about Y, moved by (0.6, 0.1, -0.4) x diagonal");
        w.transformed(n, n, "tilted_moved", 1.0, V(1, 2, 0.5), 60, V(-0.3, 0.5, 0.2),
                      "turned 60 deg about the tilted axis (1, 2, 0.5), moved by (-0.3, 0.5, 0.2) x diagonal");
        w.transformed(n, n, "scale001", 0.01, V::UnitY(), 0, V::Zero(),
                      "whole character x0.01 (meshes, skeleton, clip translations)");
        w.transformed(n, n, "scale100", 100.0, V::UnitY(), 0, V::Zero(), "whole character x100");
    }
}

/// Issue 12's joint renames: the source renamed into each NamingStyle (OUT/SOURCE_STYLE.gltf, the sample's
/// file with its joint names changed) onto targets of the set whose reference is renamed alike. The weights
/// and numbers must be the unrenamed case's (same_as): sides come from geometry (findJointSymmetry), never
/// from names. For 0 A.D.'s names suffix_underscore (bipeds) and prefix_lower (horses) change nothing; they
/// stay as the identity rename.
void namingCases(SetWriter& w) {
    for (NamingStyle style : allNamingStyles()) {
        const std::string tag = namingStyleName(style);
        const std::string sourcePath = w.renamedSample("m_naked", style);
        w.renamedCase("f_dress", tag, sourcePath, w.renamedSample("f_dress", style),
                      "m_naked and f_dress.gltf renamed (" + tag + ", e.g. " + renamedJoint("arm_L", style) +
                          ") onto f_dress.obj, committed markers");
        // The re-posed reference made by the makers on the renamed rig (names resolved in its style).
        w.renamed("m_naked_arms_up45", tag, sourcePath,
                  reposeCharacter(renameJoints(w.sample("m_naked"), style), armsRaised(45)),
                  "m_naked renamed (" + tag + ") onto m_naked_arms_up45.obj; reference: the renamed m_naked re-posed");
    }
    for (NamingStyle style : allNamingStyles()) {
        const std::string tag = namingStyleName(style);
        w.renamedCase("horse_tessalian", tag, w.renamedSample("horse_celtic", style),
                      w.renamedSample("horse_tessalian", style),
                      "horse_celtic and horse_tessalian.gltf renamed (" + tag + ", e.g. " +
                          renamedJoint("l_upperarm", style) + ") onto horse_tessalian.obj, committed markers");
    }
}

}  // namespace

std::vector<SetCase> writeTestSet(const std::string& samplesDir, const std::string& markersDir,
                                  const std::string& outDir) {
    SetWriter w(samplesDir, markersDir, outDir);
    issue4Cases(w);
    humanCases(w);
    horseCases(w);
    reversedCases(w);
    invarianceCases(w);
    w.split("m_naked", "m_naked", "split", {"thigh_L", "thigh_R"}, false,
            "two meshes split at the hips by dominant joint (legs: thigh_L/R subtrees), seam vertices in both");
    w.partsReposed("m_naked", {"thigh_L", "thigh_R"}, legsApart(30),
                   "m_naked split at the hips as m_naked_split, each part weighted by its own side's joints only (the "
                   "seam's copies differ), onto itself with the legs apart 30 deg each");
    w.split("horse_celtic", "horse_celtic", "split", {"neck"}, false,
            "two meshes split at the neck by dominant joint (neck subtree), seam vertices in both");
    w.partsReposed("horse_celtic", {"neck"}, {{"neck", V::UnitX(), -30}},
                   "horse_celtic split at the neck as horse_celtic_split, own-side weights, onto itself with the neck "
                   "raised 30 deg");
    for (const char* t : {"f_dress", "m_pants"})
        w.partsOnto("m_naked", t, {"thigh_L", "thigh_R"},
                    "m_naked_parts_rig (split at the hips, own-side weights) onto the sample split alike, its own-side "
                    "rig the reference; committed markers");
    w.partsOnto("horse_celtic", "horse_tessalian", {"neck"},
                "horse_celtic_parts_rig (split at the neck, own-side weights) onto horse_tessalian split alike; "
                "committed markers");
    w.layered("m_naked", "m_naked", "m_pants",
              "m_pants (its artist's rig) over m_naked as a second mesh: clothes over a body, their torsos coincide; "
              "committed m_naked_to_m_pants markers");
    w.partsSelf("m_naked", {"thigh_L", "thigh_R"},
                "m_naked_parts (legs their own meshes, each part weighted by its own side's joints) onto its own OBJ");
    w.partsSelf("horse_celtic", {"neck"},
                "horse_celtic_parts (the neck its own mesh, own-side weights) onto its own OBJ");
    for (const char* t : {"f_dress", "m_robe", "f_armor_dress", "m_hero_tunic", "m_pants"})
        w.committed("real", "m_naked", t, "artist-rigged sample (0 A.D.), committed Biped-rule markers");
    w.committed("real", "horse_celtic", "horse_tessalian",
                "artist-rigged breed (0 A.D.), committed horse-rule markers");
    namingCases(w);
    return w.cases();
}

void writeCaseTable(const std::vector<SetCase>& cases, const std::string& path) {
    std::ofstream out(path);
    if (!out) throw InputError(path, "cannot write the case table");
    out << "name\tgroup\tsource\ttarget\treference\tmarkers\thow\tsame_as\n";
    for (const SetCase& c : cases)
        out << c.name << "\t" << c.group << "\t" << c.source << "\t" << c.target << "\t" << c.reference << "\t"
            << c.markers << "\t" << c.how << "\t" << c.sameAs << "\n";
    if (!out) throw InputError(path, "write failed");
}

}  // namespace rt::tools
