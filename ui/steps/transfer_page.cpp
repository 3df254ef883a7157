#include "ui/steps/transfer_page.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>

#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/steps/page_widgets.h"
#include "ui/workers/built_stages.h"

namespace rt::ui {

namespace {

QDoubleSpinBox* doubleField(const char* name, double lo, double hi, int decimals, double value, const QString& tip) {
    auto* s = new QDoubleSpinBox;
    s->setObjectName(name);
    s->setRange(lo, hi);
    s->setDecimals(decimals);
    s->setValue(value);
    s->setToolTip(tip);
    return s;
}

}  // namespace

TransferPage::TransferPage(const QString& title, Document* doc, const StageWorker* worker, QWidget* parent)
    : StepPage(4, title, doc, worker, parent) {
    buildSettings();
    m_summary = new QLabel;
    m_summary->setWordWrap(true);
    auto* runRow = new QHBoxLayout;
    runRow->addWidget(makeRunButton(tr("Transfer skeleton and skin (Ctrl+Return)")));
    runRow->addWidget(m_summary, 1);
    addRow(runRow);
    buildJointEditor();
    refreshJointEditor();
}

void TransferPage::buildSettings() {
    const TransferSettings defaults;
    m_matchDistance = doubleField("matchDistance", 0.1, 20, 2, 100 * defaults.maxDistance,
                                  tr("A match is trusted within this share of the target's bounding-box diagonal; "
                                     "the weights of the others are inpainted"));
    m_matchDistance->setSuffix(tr(" %"));
    m_matchAngle = doubleField("matchAngle", 1, 180, 0, defaults.maxNormalAngle, tr("... and where the normals agree within this angle"));
    m_matchAngle->setSuffix(tr("°"));
    m_smoothing = new QSpinBox;
    m_smoothing->setObjectName("smoothing");
    m_smoothing->setRange(0, 100);
    m_smoothing->setValue(defaults.smoothingIterations);
    m_smoothing->setToolTip(tr("Averaging passes over the inpainted weights"));
    m_skinStiffness = doubleField("skinStiffness", 0, 0.01, 5, defaults.skinStiffness,
                                  tr("The weights are read off a second fit that ends at this stiffness "
                                     "(lower follows the surface more closely); \"one fit\" uses the skeleton's"));
    m_skinStiffness->setSingleStep(0.0001);
    m_skinStiffness->setSpecialValueText(tr("one fit"));
    m_markerPull = doubleField("markerPull", 0, 1, 2, defaults.markerPull,
                               tr("Where the surface around a joint is untrusted (a knee under a robe), the markers "
                                  "near it slide it along its bone, by this share; \"off\" keeps the surface's placement"));
    m_markerPull->setSingleStep(0.1);
    m_markerPull->setSpecialValueText(tr("off"));
    m_poseFit = new QCheckBox(tr("pose fit"));
    m_poseFit->setObjectName("poseFit");
    m_poseFit->setChecked(defaults.poseFit);
    m_poseFit->setToolTip(
        tr("First pose the source by its own skeleton onto the target (an arm raised, a leg apart), "
           "so that everything after compares the target with the source standing like it; "
           "changing it makes step 4's correspondence stale"));
    for (QDoubleSpinBox* s : {m_matchDistance, m_matchAngle, m_skinStiffness, m_markerPull})
        connect(s, &QDoubleSpinBox::valueChanged, this, &TransferPage::push);
    connect(m_smoothing, &QSpinBox::valueChanged, this, &TransferPage::push);
    connect(m_poseFit, &QCheckBox::toggled, this, &TransferPage::push);
    // A grid of two settings a row: the page is narrow between the docks, and nothing may be cut.
    auto* grid = new QGridLayout;
    auto* match = new QHBoxLayout;
    match->addWidget(m_matchDistance);
    match->addWidget(m_matchAngle);
    grid->addWidget(new QLabel(tr("trusted match within")), 0, 0);
    grid->addLayout(match, 0, 1);
    grid->addWidget(new QLabel(tr("smoothing")), 0, 2);
    grid->addWidget(m_smoothing, 0, 3);
    grid->addWidget(new QLabel(tr("skin fit stiffness")), 1, 0);
    grid->addWidget(m_skinStiffness, 1, 1);
    grid->addWidget(new QLabel(tr("marker pull")), 1, 2);
    grid->addWidget(m_markerPull, 1, 3);
    grid->addWidget(m_poseFit, 2, 0);
    grid->setColumnStretch(4, 1);
    addRow(grid);
}

void TransferPage::buildJointEditor() {
    // Placing a joint by hand (after the transfer): the rig changes at once, the clips follow, and the
    // placement is kept for the next transfers.
    m_placeJoint = new QComboBox;
    m_placeJoint->setObjectName("placeJoint");
    m_placeJoint->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    m_placeJoint->setMinimumContentsLength(12);
    m_placeJoint->setToolTip(tr("A joint of the transferred skeleton to place by hand"));
    connect(m_placeJoint, &QComboBox::currentIndexChanged, this, &TransferPage::jointChosen);
    auto* jointRow = new QHBoxLayout;
    const char* axes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
        m_jointPos[k] = doubleField("", -1e4, 1e4, 3, 0.0, {});
        m_jointPos[k]->setObjectName(QString("jointPos") + axes[k]);
        m_jointPos[k]->setSingleStep(0.01);
        m_jointPos[k]->setPrefix(QString(axes[k]) + " ");
        connect(m_jointPos[k], &QDoubleSpinBox::valueChanged, this, [this, k](double v) {
            // Only the edited axis changes (the others keep their unrounded values).
            const auto& rig = m_doc->state().transferred;
            const int j = jointBeingPlaced();
            if (j < 0) return;
            Eigen::Vector3d position = rig->skeleton.joints[j].globalBind.block<3, 1>(0, 3);
            position[k] = v;
            commands::placeJoint(*m_doc, rig->skeleton.joints[j].name, position);
        });
        jointRow->addWidget(m_jointPos[k]);
    }
    jointRow->addStretch(1);
    addRow(labelledRow({{tr("place joint"), m_placeJoint}}));
    addRow(jointRow);
}

void TransferPage::push() {
    TransferSettings t;
    t.poseFit = m_poseFit->isChecked();
    t.maxDistance = m_matchDistance->value() / 100.0;
    t.maxNormalAngle = m_matchAngle->value();
    t.smoothingIterations = m_smoothing->value();
    t.skinStiffness = m_skinStiffness->value();
    t.markerPull = m_markerPull->value();
    commands::setTransferSettings(*m_doc, t);
}

void TransferPage::showParameters() {
    const TransferSettings& t = m_doc->project().transferSettings;
    const QSignalBlocker b1(m_matchDistance), b2(m_matchAngle), b3(m_smoothing), b4(m_skinStiffness), b5(m_markerPull),
        b6(m_poseFit);
    m_matchDistance->setValue(100 * t.maxDistance);
    m_matchAngle->setValue(t.maxNormalAngle);
    m_smoothing->setValue(t.smoothingIterations);
    m_skinStiffness->setValue(t.skinStiffness);
    m_markerPull->setValue(t.markerPull);
    m_poseFit->setChecked(t.poseFit);
}

void TransferPage::refresh() {
    setRunEnabled(transferBuiltIn() && m_doc->hasResult(Stage::Correspondence));
    setNote(transferBuiltIn() ? (m_doc->isStale(Stage::Transfer) ? tr("Result is stale.") : QString())
                              : tr("The skeleton and skin transfer stage is not part of this build yet."));
    const auto& r = m_doc->state().transferred;
    m_summary->setText(r ? tr("Rigged target: %1 joints, %2 clips").arg(r->skeleton.jointCount()).arg(r->animations.size())
                         : tr("No transfer yet."));
}

int TransferPage::jointBeingPlaced() const {
    const auto& rig = m_doc->state().transferred;
    return rig ? rig->skeleton.find(m_placeJoint->currentText().toStdString()) : -1;
}

void TransferPage::chooseJoint(int j) {
    if (j >= 0 && j < m_placeJoint->count()) m_placeJoint->setCurrentIndex(j);
}

void TransferPage::refreshJointEditor() {
    const auto& rig = m_doc->state().transferred;
    const QString current = m_placeJoint->currentText();
    {
        const QSignalBlocker block(m_placeJoint);
        QStringList names;
        if (rig)
            for (const Joint& j : rig->skeleton.joints) names << QString::fromStdString(j.name);
        QStringList shown;
        for (int i = 0; i < m_placeJoint->count(); ++i) shown << m_placeJoint->itemText(i);
        if (shown != names) {
            m_placeJoint->clear();
            m_placeJoint->addItems(names);
            const int keep = names.indexOf(current);
            m_placeJoint->setCurrentIndex(keep >= 0 ? keep : (names.isEmpty() ? -1 : 0));
        }
    }
    const int j = jointBeingPlaced();
    m_placeJoint->setEnabled(rig != nullptr);
    for (int k = 0; k < 3; ++k) {
        const QSignalBlocker block(m_jointPos[k]);
        m_jointPos[k]->setEnabled(j >= 0);
        m_jointPos[k]->setValue(j >= 0 ? rig->skeleton.joints[j].globalBind(k, 3) : 0.0);
    }
}

}  // namespace rt::ui
