// .rtproj files: round trip, relative paths, atomic replacement, clear errors for broken files.
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/error.h"
#include "core/pipeline/project_stages.h"
#include "core/pipeline/stages.h"
#include "core/project/project.h"

using namespace rt;

class TestProject : public QObject {
    Q_OBJECT
    QTemporaryDir m_tmp;

    std::string path(const char* name) const { return m_tmp.filePath(name).toStdString(); }
    void write(const std::string& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
    /// Names in the file's folder that start with its name: the file and anything written aside of it.
    static std::vector<std::string> filesBeside(const std::string& file) {
        const std::filesystem::path f(file);
        std::vector<std::string> names;
        for (const auto& e : std::filesystem::directory_iterator(f.parent_path()))
            if (e.path().filename().string().rfind(f.filename().string(), 0) == 0) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }

private slots:
    void roundTrip() {
        Project p;
        p.sourcePath = RT_SAMPLES_DIR "/m_naked.gltf";
        p.targetPath = RT_SAMPLES_DIR "/f_dress.obj";
        p.candidateParams.count = 17;
        p.candidateParams.geodesic = false;
        p.candidateParams.seed = 9;
        p.correspondenceParams.solver = Solver::LBFGS;
        p.correspondenceParams.fairingRounds = 12;
        p.correspondenceMethod = "closest";
        p.exportSettings.maxInfluences = 3;
        p.exportSettings.path = m_tmp.filePath("out/walker.glb").toStdString();
        p.markers.pairs.push_back({3, 5, {1, 2, 3}, {4, 5, 6}});
        p.markers.pairs.push_back({7, 11, {0.5, 0, 0}, {0, 0.25, 0}});
        CandidateResult heads;
        heads.heads = {1, 2, 3};
        heads.clusterOf = {0, 0, 1, 2};
        p.sourceCandidates = std::make_shared<const CandidateResult>(heads);
        CorrespondenceResult c;
        c.targetToSource = {{4, {0.2, 0.3, 0.5}}, {9, {1, 0, 0}}};
        c.targetResidual = {0.01, 0.02};
        c.alignment(0, 3) = 2.5;
        c.markerResidual = {0.1, 0.2};
        p.setCorrespondence(std::make_shared<const CorrespondenceResult>(c));
        p.markerResidual[1] = std::numeric_limits<double>::quiet_NaN();  // the second pair moved since
        p.wizardStep = 3;
        p.transferSettings = {0.015, 30.0, 4, 0.0, 0.5, false};
        p.jointPlacements = {{"leg_L", {0.3, 1.05, -0.04}}, {"hip", {0, 2.3, 0.01}}};
        p.weightEdits = {{112, {{"spine1", 0.589}, {"spine", 0.411}}}, {7, {{"upper_arm.L.01", 1.0}}}};
        const std::string file = path("a.rtproj");
        saveProject(p, file);
        QCOMPARE(filesBeside(file), std::vector<std::string>{"a.rtproj"});  // nothing written aside is left
        const Project q = loadProject(file);
        QCOMPARE(q.sourcePath, std::filesystem::path(p.sourcePath).lexically_normal().string());
        QCOMPARE(q.targetPath, std::filesystem::path(p.targetPath).lexically_normal().string());
        QCOMPARE(q.exportSettings.path, p.exportSettings.path);
        QCOMPARE(q.candidateParams.count, 17);
        QCOMPARE(q.candidateParams.geodesic, false);
        QCOMPARE(q.candidateParams.seed, 9u);
        QVERIFY(q.correspondenceParams.solver == Solver::LBFGS);
        QCOMPARE(q.correspondenceParams.fairingRounds, 12);
        QCOMPARE(q.correspondenceMethod, std::string("closest"));
        QCOMPARE(q.exportSettings.maxInfluences, 3);
        QCOMPARE(q.markers.size(), 2);
        QCOMPARE(q.markers.pairs[1].target, 11);
        QCOMPARE(q.markers.pairs[0].targetPosition.z(), 6.0);
        QVERIFY(q.sourceCandidates && !q.targetCandidates);  // none computed: none saved
        QCOMPARE(q.sourceCandidates->heads, p.sourceCandidates->heads);
        QCOMPARE(q.sourceCandidates->clusterOf, p.sourceCandidates->clusterOf);
        QVERIFY(q.hasCorrespondence());
        QCOMPARE(q.correspondence->targetToSource[0].face, 4);
        QCOMPARE(q.correspondence->targetToSource[0].bary.z(), 0.5);
        QCOMPARE(q.correspondence->alignment(0, 3), 2.5);
        // The pairs' residuals are saved as the correspondence's (a pair changed since: NaN, written null).
        QCOMPARE(q.markerResidual.size(), size_t(2));
        QCOMPARE(q.markerResidual[0], 0.1);
        QVERIFY(std::isnan(q.markerResidual[1]));
        QCOMPARE(q.wizardStep, 3);
        QCOMPARE(q.transferSettings.maxDistance, 0.015);
        QCOMPARE(q.transferSettings.maxNormalAngle, 30.0);
        QCOMPARE(q.transferSettings.smoothingIterations, 4);
        QCOMPARE(q.transferSettings.skinStiffness, 0.0);
        QCOMPARE(q.transferSettings.markerPull, 0.5);
        QCOMPARE(q.transferSettings.poseFit, false);
        QCOMPARE(q.jointPlacements.size(), size_t(2));
        QCOMPARE(q.jointPlacements[0].joint, std::string("leg_L"));
        QCOMPARE(q.jointPlacements[0].position.y(), 1.05);
        QCOMPARE(q.jointPlacements[1].position.z(), 0.01);
        QCOMPARE(q.weightEdits.size(), size_t(2));  // step 6's touch-up, in the project file itself
        QCOMPARE(q.weightEdits[0].vertex, 112);
        QCOMPARE(q.weightEdits[0].weights.size(), size_t(2));
        QCOMPARE(q.weightEdits[0].weights[0].first, std::string("spine1"));
        QCOMPARE(q.weightEdits[0].weights[1].second, 0.411);
        QCOMPARE(q.weightEdits[1].weights[0].first, std::string("upper_arm.L.01"));
        QVERIFY(missingInputs(q).empty());
    }

    void pathsAreRelativeToTheProject() {
        QDir(m_tmp.path()).mkpath("proj/inputs");
        write(path("proj/inputs/s.obj"), "v 0 0 0\n");
        Project p;
        p.sourcePath = path("proj/inputs/s.obj");
        p.targetPath = path("proj/inputs/t.obj");  // does not exist
        saveProject(p, path("proj/p.rtproj"));
        std::ifstream in(path("proj/p.rtproj"));
        const std::string text((std::istreambuf_iterator<char>(in)), {});
        QVERIFY2(text.find("\"inputs/s.obj\"") != std::string::npos, text.c_str());
        // Move the whole folder: the project still finds its inputs.
        std::filesystem::rename(path("proj"), path("moved"));
        const Project q = loadProject(path("moved/p.rtproj"));
        QCOMPARE(q.sourcePath, path("moved/inputs/s.obj"));
        const auto missing = missingInputs(q);
        QCOMPARE(missing.size(), size_t(1));
        QCOMPARE(missing[0], path("moved/inputs/t.obj"));
    }

    void olderProjectsPoseTheSource() {
        // A project written before the pose fit had its setting: the transfer poses the source (the default).
        const std::string file = path("old.rtproj");
        write(file, R"({"format": "rigtransfer-project", "version": 1, "inputs": {},
                        "transfer": {"maxDistance": 0.02, "maxNormalAngle": 45.0, "smoothing": 8, "markerPull": 0.5}})");
        const Project q = loadProject(file);
        QCOMPARE(q.transferSettings.markerPull, 0.5);
        QCOMPARE(q.transferSettings.poseFit, true);
        QVERIFY(TransferSettings{}.poseFit);
        write(file, R"({"format": "rigtransfer-project", "version": 1, "inputs": {}, "transfer": {"poseFit": false}})");
        QCOMPARE(loadProject(file).transferSettings.poseFit, false);
    }

    void stagesTakeTheirParametersFromTheProject() {
        // core/pipeline decides for the app and the CLI: every step 5 setting reaches the transfer's parameters.
        Project p;
        p.transferSettings = {0.015, 30.0, 4, 0.0, 0.5, false};
        p.correspondenceParams.solver = Solver::LBFGS;
        p.jointPlacements = {{"hip", {0, 2.3, 0.01}}};
        p.candidateParams.count = 7;
        TransferParams t = transferParamsOf(p);
        QCOMPARE(t.skin.maxDistance, 0.015);
        QCOMPARE(t.skin.maxNormalAngle, 30.0);
        QCOMPARE(t.skin.smoothingIterations, 4);
        QCOMPARE(t.skinStiffnessEnd, 0.0);
        QCOMPARE(t.skeleton.markerPull, 0.5);
        QCOMPARE(t.prefit.enabled, false);
        QVERIFY(t.fitting.solver == Solver::LBFGS);
        QCOMPARE(t.jointPlacements.size(), size_t(1));
        QVERIFY(t.correspondence == CorrespondenceMethod::Fitted);
        QVERIFY(transferParamsOf(p, false).correspondence == CorrespondenceMethod::ClosestPoint);
        p.correspondenceMethod = "closest";
        QVERIFY(transferParamsOf(p).correspondence == CorrespondenceMethod::ClosestPoint);
        QCOMPARE(correspondenceMethodName(correspondenceMethodOf(p)), std::string("closest"));
        QCOMPARE(candidateParamsOf(p).first.count, 14);  // the source gets 2k candidates, the target k
        QCOMPARE(candidateParamsOf(p).second.count, 7);
        // The correspondence is reused only while it is current.
        QVERIFY(!reusableCorrespondence(p, false));
        CorrespondenceResult c;
        c.targetResidual = {0.25};
        p.setCorrespondence(std::make_shared<const CorrespondenceResult>(c));
        QVERIFY(reusableCorrespondence(p, false));
        QCOMPARE(reusableCorrespondence(p, false)->targetResidual, std::vector<double>{0.25});
        QVERIFY(!reusableCorrespondence(p, true));
        // Step 5 reuses it while current; the pose fit runs only with the fitted method.
        QVERIFY(transferStageParams(p, false).givenCorrespondence);
        QVERIFY(!transferStageParams(p, true).givenCorrespondence);
        p.transferSettings.poseFit = true;
        QVERIFY(!posesSource(transferParamsOf(p)));  // "closest" (set above)
        p.correspondenceMethod = "fitted";
        QVERIFY(posesSource(transferParamsOf(p)));
        TransferParams baseline = transferParamsOf(p);
        baseline.baseline = true;
        QVERIFY(!posesSource(baseline));
        p.exportSettings.maxInfluences = 3;
        QCOMPARE(exportOptionsOf(p).maxInfluences, 3);
    }

    void staleResults() {
        Project p;
        p.setCorrespondence(std::make_shared<const CorrespondenceResult>());
        StageStamps s;
        const StageResults r = stageResults(p, true, true);
        QVERIFY(r[int(Stage::Load)] && !r[int(Stage::Candidates)] && !r[int(Stage::Markers)]);
        QVERIFY(r[int(Stage::Correspondence)] && r[int(Stage::Transfer)]);
        s.touched[int(Stage::Markers)] = 3;
        s.correspondenceBasis = 3, s.correspondenceStamp = 4;
        s.transferBasis = 4, s.transferStamp = 5;
        QCOMPARE(currentBasis(s, r, Stage::Correspondence), Serial(3));
        QCOMPARE(currentBasis(s, r, Stage::Transfer), Serial(4));  // the correspondence it uses
        QVERIFY(!isStale(s, r, Stage::Correspondence) && !isStale(s, r, Stage::Transfer));
        s.touched[int(Stage::Correspondence)] = 6;  // a correspondence parameter changed: both are stale
        QVERIFY(isStale(s, r, Stage::Correspondence) && isStale(s, r, Stage::Transfer));
        QCOMPARE(s.latest(), Serial(6));
        QVERIFY(!isStale(s, stageResults(p, true, false), Stage::Transfer));  // no rig: nothing stale
    }

    void reopenedResultsMustFitTheInputs() {
        // A project's cached results against the inputs as loaded now (a changed file invalidates them).
        Project p;
        CandidateResult c;
        c.heads = {0, 9};
        c.clusterOf = std::vector<int>(10, 0);
        p.sourceCandidates = p.targetCandidates = std::make_shared<const CandidateResult>(c);
        CorrespondenceResult r;
        r.targetToSource.resize(10);
        p.setCorrespondence(std::make_shared<const CorrespondenceResult>(r));
        DroppedResults d = dropUnfitResults(p, 10, 10);
        QVERIFY(!d.candidates && !d.correspondence);
        QVERIFY(p.sourceCandidates && p.correspondence);
        d = dropUnfitResults(p, 9, 10);  // the source lost a vertex: head 9 is outside, both sides go
        QVERIFY(d.candidates && !d.correspondence);
        QVERIFY(!p.sourceCandidates && !p.targetCandidates && p.correspondence);
        d = dropUnfitResults(p, 9, 11);  // another target
        QVERIFY(d.correspondence && !p.correspondence && p.markerResidual.empty());
        // What a reopened project keeps counts as current.
        p.sourceCandidates = std::make_shared<const CandidateResult>(c);
        p.setCorrespondence(std::make_shared<const CorrespondenceResult>(r));
        const StageResults results = stageResults(p, true, false);
        QVERIFY(!isStale(openedProjectStamps(), results, Stage::Candidates));
        QVERIFY(!isStale(openedProjectStamps(), results, Stage::Correspondence));
    }

    void markerResidualsInDiagonalUnits() {
        TriMesh src, tgt;
        src.V = Eigen::MatrixX3d::Zero(2, 3);
        src.V(1, 0) = 1;
        tgt.V = Eigen::MatrixX3d::Zero(2, 3);
        tgt.V(1, 0) = 2;  // diagonal 2
        MarkerSet m;
        m.pairs.push_back({0, 0, {}, {}});
        m.pairs.push_back({1, 1, {}, {}});
        CorrespondenceResult r;  // identity alignment: the second marker lies 1 off, half the diagonal
        fillMarkerResiduals(r, src, tgt, m);
        QCOMPARE(r.markerResidual, (std::vector<double>{0.0, 0.5}));
        r.markerResidual = {0.1};
        fillMarkerResiduals(r, src, tgt, m);  // the method's own residuals stay
        QCOMPARE(r.markerResidual, std::vector<double>{0.1});
    }

    void saveReplacesAtomically() {
        const std::string file = path("b.rtproj");
        Project p;
        p.wizardStep = 1;
        saveProject(p, file);
        p.wizardStep = 2;
        saveProject(p, file);
        QCOMPARE(loadProject(file).wizardStep, 2);
        QCOMPARE(filesBeside(file), std::vector<std::string>{"b.rtproj"});
        QVERIFY_THROWS_EXCEPTION(InputError, saveProject(p, path("no/such/folder/c.rtproj")));
    }

    void simultaneousSavesDoNotCollide() {
        // The app's autosave and another save of the same file at once: each writes its own aside file, so
        // the result is always one whole version, never a mix, and no save fails for the other's rename.
        QDir(m_tmp.path()).mkpath("both");
        const std::string file = path("both/p.rtproj");
        std::atomic<int> failures{0};
        auto saver = [&](int step) {
            Project p;
            p.wizardStep = step;
            for (int i = 0; i < 40; ++i) {
                p.markers.pairs.assign(50 * step, {1, 2, {1, 2, 3}, {4, 5, 6}});
                try {
                    saveProject(p, file);
                } catch (const std::exception&) {
                    ++failures;
                }
            }
        };
        std::thread a(saver, 1), b(saver, 2);
        a.join();
        b.join();
        QCOMPARE(failures.load(), 0);
        const Project q = loadProject(file);
        QVERIFY(q.wizardStep == 1 || q.wizardStep == 2);
        QCOMPARE(q.markers.size(), 50 * q.wizardStep);
        QCOMPARE(filesBeside(file), std::vector<std::string>{"p.rtproj"});
    }

    void loadRejectsBadFiles_data() {
        // A version-1 project with empty inputs and the given further fields.
        const auto withInputs = [](const char* fields) {
            return QString(R"({"format": "rigtransfer-project", "version": 1, "inputs": {}, %1})").arg(fields);
        };
        QTest::addColumn<QString>("content");
        QTest::addColumn<QString>("expected");
        QTest::newRow("empty") << "" << "not a valid project file";
        QTest::newRow("truncated") << "{\"format\": \"rigtransfer-project\", \"vers" << "not a valid project file";
        QTest::newRow("other json") << "{\"hello\": 1}" << "not a RigTransfer project";
        QTest::newRow("newer version") << "{\"format\": \"rigtransfer-project\", \"version\": 99, \"inputs\": {}}" << "version 99";
        QTest::newRow("no inputs") << "{\"format\": \"rigtransfer-project\", \"version\": 1}" << "bad field";
        QTest::newRow("bad marker") << withInputs("\"markers\": [{\"source\": \"x\"}]")
                                    << "marker source must be an integer";
        QTest::newRow("bad solver") << withInputs("\"correspondence\": {\"solver\": \"magic\"}")
                                    << "unknown solver 'magic'";
        // Regression files: found by fuzz/fuzz_project_file (a number where a string belongs crashed the reader;
        // a huge number where an integer belongs was cast with undefined behaviour).
        auto file = [](const char* name) {
            QFile f(QString(RT_TEST_DATA_DIR "/projects/") + name);
            return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString("missing test file");
        };
        QTest::newRow("fuzz: format is a number") << file("fuzz_format_number.rtproj") << "wrong type";
        QTest::newRow("wrong field types") << file("wrong_types.rtproj") << "bad field";
        // A number far outside int ("version": 7.7e78) was cast, undefined behaviour (fuzz, UBSan).
        QTest::newRow("fuzz: huge version") << file("fuzz_huge_version.rtproj") << "version is not a supported integer";
        QTest::newRow("float index") << withInputs("\"markers\": [{\"source\": 1e30, \"target\": 2}]")
                                     << "marker source must be an integer";
        QTest::newRow("huge index") << withInputs("\"markers\": [{\"source\": 1, \"target\": 99999999999}]")
                                    << "marker target is out of range";
        QTest::newRow("negative seed") << withInputs("\"candidates\": {\"seed\": -5}")
                                       << "seed is out of range";
        QTest::newRow("negative match distance") << withInputs("\"transfer\": {\"maxDistance\": -0.1}")
                                                 << "maxDistance is out of range";
        QTest::newRow("text stiffness") << withInputs("\"transfer\": {\"skinStiffness\": \"low\"}")
                                        << "skinStiffness must be a number";
        QTest::newRow("marker pull above 1") << withInputs("\"transfer\": {\"markerPull\": 2}")
                                             << "markerPull is out of range";
        QTest::newRow("negative marker pull") << withInputs("\"transfer\": {\"markerPull\": -0.5}")
                                              << "markerPull is out of range";
        QTest::newRow("text marker pull") << withInputs("\"transfer\": {\"markerPull\": \"strong\"}")
                                          << "markerPull must be a number";
        QTest::newRow("numeric pose fit") << withInputs("\"transfer\": {\"poseFit\": 1}")
                                          << "poseFit must be true or false";
        QTest::newRow("text pose fit") << withInputs("\"transfer\": {\"poseFit\": \"yes\"}")
                                       << "poseFit must be true or false";
        QTest::newRow("float smoothing") << withInputs("\"transfer\": {\"smoothing\": 2.5}")
                                         << "smoothing must be an integer";
        QTest::newRow("placement without name") << withInputs("\"jointPlacements\": [{\"position\": [0, 1, 2]}]")
                                                << "needs a joint name";
        QTest::newRow("placement short position") << withInputs("\"jointPlacements\": [{\"joint\": \"hip\", \"position\": [0, 1]}]")
                                                  << "'hip' needs a position of 3 numbers";
        QTest::newRow("weight edit above 1") << withInputs("\"weightEdits\": [{\"vertex\": 3, \"weights\": [[\"hip\", 1.5]]}]")
                                             << "vertex 3: weight outside 0..1";
        QTest::newRow("weight edit without joint") << withInputs("\"weightEdits\": [{\"vertex\": 3, \"weights\": [[0.5]]}]")
                                                   << "weights are [joint, weight] pairs";
        QTest::newRow("negative edit vertex") << withInputs("\"weightEdits\": [{\"vertex\": -2, \"weights\": []}]")
                                              << "weight edit vertex is out of range";
        QTest::newRow("float face") << withInputs("\"results\": {\"correspondence\": {\"faces\": [2.5e40], \"bary\": [[1, 0, 0]]}}")
                                    << "faces must be an integer";
    }
    void loadRejectsBadFiles() {
        QFETCH(QString, content);
        QFETCH(QString, expected);
        const std::string file = path("bad.rtproj");
        write(file, content.toStdString());
        try {
            loadProject(file);
            QFAIL("no error");
        } catch (const InputError& e) {
            const QString what = QString::fromStdString(e.what());
            QVERIFY2(what.contains("bad.rtproj"), qPrintable(what));
            QVERIFY2(what.contains(expected), qPrintable(what));
        }
    }

    void missingProjectFile() {
        QVERIFY_THROWS_EXCEPTION(InputError, loadProject(path("nothing.rtproj")));
    }
};

QTEST_GUILESS_MAIN(TestProject)
#include "test_project.moc"
