// Weight touch-up (core/rig/weight_touchup.h) on meshes with known answers.
#include <QtTest>

#include "core/rig/weight_touchup.h"

using namespace rt;

namespace {

/// A strip of `n` vertices in a row (triangles between two rows: vertex i and i + n), joint 0 on the left
/// half, joint 1 on the right half: a hard seam in the middle.
TriMesh strip(int n) {
    TriMesh m;
    m.V.resize(2 * n, 3);
    for (int i = 0; i < n; ++i) m.V.row(i) << i, 0, 0, m.V.row(n + i) << i, 1, 0;
    m.F.resize(2 * (n - 1), 3);
    for (int i = 0; i + 1 < n; ++i) m.F.row(2 * i) << i, i + 1, n + i, m.F.row(2 * i + 1) << i + 1, n + i + 1, n + i;
    return m;
}

VertexWeights seam(int n) {
    VertexWeights W(2 * n);
    for (int i = 0; i < n; ++i) W[i] = W[n + i] = {{i < n / 2 ? 0 : 1, 1.0}};
    return W;
}

double weightOf(const std::vector<Influence>& list, int joint) {
    double w = 0;
    for (const auto& i : list) w += i.joint == joint ? i.weight : 0;
    return w;
}

double sum(const std::vector<Influence>& list) {
    double s = 0;
    for (const auto& i : list) s += i.weight;
    return s;
}

}  // namespace

class TestWeightTouchup : public QObject {
    Q_OBJECT
private slots:
    void neighboursOfAStrip() {
        const auto n = vertexAdjacency(strip(4));
        QCOMPARE(n[0], (std::vector<int>{1, 4}));
        QCOMPARE(n[1], (std::vector<int>{0, 2, 4, 5}));
    }

    void normaliseScalesToOne() {
        VertexWeights W = {{{0, 2.0}, {1, 2.0}}, {{3, 0.5}, {4, -1.0}}, {}};
        normalizeWeights(W);
        QCOMPARE(weightOf(W[0], 0), 0.5);
        QCOMPARE(W[1].size(), size_t(1));  // the negative weight is dropped
        QCOMPARE(weightOf(W[1], 3), 1.0);
        QVERIFY(W[2].empty());  // no weights: stays empty
    }

    void smoothingSoftensTheSeamOnly() {
        const TriMesh m = strip(8);
        VertexWeights W = seam(8);
        const auto n = vertexAdjacency(m);
        smoothWeights(W, n, std::vector<double>(W.size(), 1.0));
        // Next to the seam both joints now share the vertex; far from it nothing changed; sums stay 1.
        QVERIFY(weightOf(W[3], 0) > 0 && weightOf(W[3], 0) < 1 && weightOf(W[3], 1) > 0);
        QVERIFY(weightOf(W[4], 1) > 0 && weightOf(W[4], 1) < 1);
        QCOMPARE(weightOf(W[0], 0), 1.0);
        QCOMPARE(weightOf(W[7], 1), 1.0);
        for (const auto& list : W) QVERIFY(std::abs(sum(list) - 1) < 1e-12);
        // Vertex 3 (row 0): neighbours 2, 4, 10, 11; only 4 is joint 1's → a quarter of joint 1.
        QVERIFY(std::abs(weightOf(W[3], 1) - 0.25) < 1e-12);
        // Amount 0 leaves a vertex alone; one joint only keeps the sum.
        VertexWeights V = seam(8);
        std::vector<double> only3(V.size(), 0.0);
        only3[3] = 0.5;
        smoothWeights(V, n, only3, 1);
        QVERIFY(std::abs(weightOf(V[3], 1) - 0.125) < 1e-12);
        QVERIFY(std::abs(weightOf(V[3], 0) - 0.875) < 1e-12);
        QCOMPARE(weightOf(V[4], 1), 1.0);
    }

    void paintingAddsAndSubtracts() {
        VertexWeights W = {{{0, 0.6}, {1, 0.4}}, {{0, 1.0}}, {}};
        paintWeight(W, {1.0, 0.5, 1.0}, 1, 0.2);
        QVERIFY(std::abs(weightOf(W[0], 1) - 0.6) < 1e-12);
        QVERIFY(std::abs(weightOf(W[0], 0) - 0.4) < 1e-12);  // the rest keeps its proportions (only joint 0)
        QVERIFY(std::abs(weightOf(W[1], 1) - 0.1) < 1e-12);
        QVERIFY(std::abs(weightOf(W[1], 0) - 0.9) < 1e-12);
        QCOMPARE(weightOf(W[2], 1), 1.0);  // nothing else there: all of it
        paintWeight(W, {1.0, 0.0, 0.0}, 1, -5.0);  // subtract more than there is: clamped at 0
        QCOMPARE(weightOf(W[0], 1), 0.0);
        QCOMPARE(weightOf(W[0], 0), 1.0);
    }

    void mirroringSwapsSides() {
        // Vertices 0 (left) and 1 (right) mirror each other; joints 0 ↔ 1, joint 2 on the plane.
        VertexWeights W = {{{0, 0.7}, {2, 0.3}}, {{1, 1.0}}};
        mirrorWeights(W, {1, 0}, {1, 0, 2}, {0, 1});  // the right side receives
        QVERIFY(std::abs(weightOf(W[1], 1) - 0.7) < 1e-12);
        QVERIFY(std::abs(weightOf(W[1], 2) - 0.3) < 1e-12);
        QCOMPARE(weightOf(W[0], 0), 0.7);  // the left side keeps its own
    }

    void strayVerticesTakeTheirNeighboursWeights() {
        // A chain of six joints 0-1-2-3-4-5; a strip of 2 × 6 vertices all on joint 5 but three: vertex 1 on
        // joint 0 (5 bones away from its neighbours'), vertex 3 on joint 2 (3 bones), vertex 11 on joint 3 (2).
        Skeleton sk;
        for (int j = 0; j < 6; ++j) {
            Joint joint;
            joint.name = "j" + std::to_string(j);
            joint.parent = j - 1;
            sk.joints.push_back(joint);
        }
        const auto n = vertexAdjacency(strip(6));
        VertexWeights W(12, {{5, 1.0}});
        W[1] = {{0, 0.9}, {1, 0.1}};
        W[3] = {{2, 1.0}};
        W[11] = {{3, 0.8}, {5, 0.2}};
        QCOMPARE(replaceStrayWeights(W, n, sk, 3), 2);
        QCOMPARE(weightOf(W[1], 5), 1.0);  // the mean of its neighbours, all on joint 5
        QCOMPARE(weightOf(W[3], 5), 1.0);
        QCOMPARE(weightOf(W[11], 3), 0.8);  // two bones from its neighbours: a blend an artist may paint, kept
        VertexWeights again(12, {{5, 1.0}});
        again[1] = {{0, 1.0}};
        QCOMPARE(replaceStrayWeights(again, n, sk, 0), 0);  // off
        QCOMPARE(weightOf(again[1], 0), 1.0);
        QCOMPARE(replaceStrayWeights(again, n, sk, 6), 0);  // five bones: not beyond six
    }

    void strayPatchesTakeTheWeightsAroundThem() {
        // Two branches from joint 0: 0-1-2 (an arm) and 0-3-4-5 (a leg); joint 2 is 5 bones from joint 5, joint
        // 0 three bones above it.
        Skeleton sk;
        for (int parent : {-1, 0, 1, 0, 3, 4}) {
            Joint joint;
            joint.name = "j" + std::to_string(sk.joints.size());
            joint.parent = parent;
            sk.joints.push_back(joint);
        }
        // On a strip of 2 × 40 all on joint 5, columns 5-6 (four vertices, each beside another of them) on joint
        // 2 (fingers weighted to the thigh they touch): the whole patch takes joint 5, its inner vertices from
        // the ones replaced first. Vertex 4 beside it blends both (0.4 on joint 2): once the patch is gone, no
        // neighbour is near joint 2, and that share is dropped too.
        const auto n = vertexAdjacency(strip(40));
        const std::vector<int> block = {5, 6, 45, 46};
        VertexWeights patch(80, {{5, 1.0}});
        for (int v : block) patch[v] = {{2, 1.0}};
        patch[4] = {{5, 0.6}, {2, 0.4}};
        QCOMPARE(replaceStrayWeights(patch, n, sk, 3), 4);  // the four took weights; vertex 4 lost a share
        for (int v : {4, 5, 6, 45, 46}) QCOMPARE(weightOf(patch[v], 5), 1.0);
        // Columns 5-8: the inner columns 6-7 touch no settled vertex and take their weights from 5 and 8.
        VertexWeights deep(80, {{5, 1.0}});
        for (int v : {5, 6, 7, 45, 46, 47}) deep[v] = {{2, 1.0}};
        deep[6] = deep[46] = {{1, 1.0}};  // joint 1 (four bones from 5) inside, to see where the inner ones' weights come from
        QCOMPARE(replaceStrayWeights(deep, n, sk, 3), 6);
        for (int v : {5, 6, 7, 45, 46, 47}) QCOMPARE(weightOf(deep[v], 5), 1.0);
        // The same patch on joint 0, three bones above joint 5 in one line (a tail's tip folded onto its root):
        // kept, but for a single vertex so far from all its neighbours.
        VertexWeights line(80, {{5, 1.0}});
        for (int v : block) line[v] = {{0, 1.0}};
        QCOMPARE(replaceStrayWeights(line, n, sk, 3), 0);
        line[6] = line[45] = line[46] = {{5, 1.0}};
        QCOMPARE(replaceStrayWeights(line, n, sk, 3), 1);
        // Half the strip on joint 2, half on joint 5, and a blend where they meet (a hem between the legs):
        // neither half is a tenth of the other, all kept.
        VertexWeights halves(80, {{5, 1.0}});
        for (int i = 0; i < 20; ++i) halves[i] = halves[40 + i] = {{2, 1.0}};
        halves[20] = {{5, 0.6}, {2, 0.4}};
        QCOMPARE(replaceStrayWeights(halves, n, sk, 3), 0);
        QCOMPARE(weightOf(halves[0], 2), 1.0);
        QCOMPARE(weightOf(halves[20], 2), 0.4);
        // A patch of 8 in 80 (columns 5-8) is just over a tenth of the 72 around it: kept.
        VertexWeights tenth(80, {{5, 1.0}});
        for (int v : {5, 6, 7, 8, 45, 46, 47, 48}) tenth[v] = {{2, 1.0}};
        QCOMPARE(replaceStrayWeights(tenth, n, sk, 3), 0);
    }

    void brushFallsOffToZero() {
        const TriMesh m = strip(5);
        const auto a = brushFalloff(m, Eigen::Vector3d(0, 0, 0), 2.0);
        QCOMPARE(a[0], 1.0);
        QCOMPARE(a[1], std::pow(1 - 0.25, 2));
        QCOMPARE(a[2], 0.0);  // at the radius
        QCOMPARE(a[5], std::pow(1 - 0.25, 2));
    }
};

QTEST_GUILESS_MAIN(TestWeightTouchup)
#include "test_weight_touchup.moc"
