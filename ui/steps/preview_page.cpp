#include "ui/steps/preview_page.h"

#include <QCheckBox>
#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListView>
#include <QPushButton>
#include <cmath>

#include "ui/document.h"
#include "ui/steps/timeline.h"
#include "ui/steps/weight_tools.h"

namespace rt::ui {

PreviewPage::PreviewPage(const QString& title, Document* doc, const StageWorker* worker, VtkViewport* targetView,
                         std::function<int()> heatJoint, QWidget* parent)
    : StepPage(5, title, doc, worker, parent) {
    m_clip = new QComboBox;
    m_play = new QPushButton(tr("Play (Space)"));
    m_play->setCheckable(true);
    m_play->setShortcut(QKeySequence(Qt::Key_Space));
    m_timeline = new Timeline;
    m_timeReadout = new QLabel(tr("bind pose"));
    m_timeReadout->setObjectName("timeReadout");
    m_speed = new QComboBox;
    m_speed->addItems({"0.25×", "0.5×", "1×", "2×"});
    m_speed->setCurrentIndex(2);
    m_heatJoint = new QComboBox;
    m_heatJoint->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    m_heatJoint->setMinimumContentsLength(14);
    auto* row = new QHBoxLayout;
    row->addWidget(new QLabel(tr("clip")));
    row->addWidget(m_clip);
    row->addWidget(m_play);
    row->addWidget(m_timeline, 1);
    addRow(row);
    auto* row2 = new QHBoxLayout;
    row2->addWidget(m_timeReadout);
    row2->addStretch(1);
    row2->addWidget(new QLabel(tr("speed")));
    row2->addWidget(m_speed);
    addRow(row2);
    auto* row3 = new QHBoxLayout;
    row3->addWidget(new QLabel(tr("weights of joint")));
    row3->addWidget(m_heatJoint);
    m_hidePropJoints = new QCheckBox(tr("hide prop joints"));
    m_hidePropJoints->setObjectName("hidePropJoints");
    m_hidePropJoints->setToolTip(tr("Hide the joints that drive no vertex (weapons, props) from the joint lists"));
    row3->addWidget(m_hidePropJoints);
    row3->addStretch(1);
    addRow(row3);
    m_weightTools = new WeightTools(doc, targetView, std::move(heatJoint));
    addRow(m_weightTools);
    connect(m_clip, &QComboBox::currentIndexChanged, this, [this](int i) { emit clipChosen(i - 1); });
    connect(m_play, &QPushButton::toggled, this, &PreviewPage::playToggled);
    connect(m_timeline, &Timeline::loopChanged, this, [this] { m_timeReadout->setText(m_timeline->readout()); });
    connect(m_heatJoint, &QComboBox::currentIndexChanged, this, [this](int i) { emit heatJointChosen(i - 1); });
    connect(m_hidePropJoints, &QCheckBox::toggled, this, &PreviewPage::propJointsHiddenChanged);
}

void PreviewPage::showInputs() {
    const LoadedCharacter* s = m_doc->source();
    const QSignalBlocker b(m_clip), b2(m_heatJoint);
    m_clip->clear();
    m_clip->addItem(tr("(bind pose)"));
    m_heatJoint->clear();
    m_heatJoint->addItem(tr("(none)"));
    if (!s) return;
    for (const auto& a : s->character.animations) m_clip->addItem(QString::fromStdString(a.name));
    for (const auto& j : s->character.skeleton.joints) m_heatJoint->addItem(QString::fromStdString(j.name));
}

void PreviewPage::showClip(int clip) {
    const QSignalBlocker b(m_clip);
    m_clip->setCurrentIndex(clip + 1);
}

void PreviewPage::showPlaying(bool on) {
    const QSignalBlocker b(m_play);
    m_play->setChecked(on);
    m_play->setText(on ? tr("Pause (Space)") : tr("Play (Space)"));
}

void PreviewPage::showHeatJoint(int joint) {
    const QSignalBlocker b(m_heatJoint);
    m_heatJoint->setCurrentIndex(joint + 1);
}

void PreviewPage::showTime(double seconds) {
    m_timeline->setTime(seconds);
    m_timeReadout->setText(m_timeline->readout());
}

double PreviewPage::speed() const { return std::pow(2.0, m_speed->currentIndex() - 2); }

bool PreviewPage::hidesPropJoints() const { return m_hidePropJoints->isChecked(); }

void PreviewPage::filterPropJoints(const std::vector<char>& drives) {
    auto* list = qobject_cast<QListView*>(m_heatJoint->view());
    if (!list) return;
    const bool hide = hidesPropJoints();
    for (int j = 0; j < static_cast<int>(drives.size()) && j + 1 < m_heatJoint->count(); ++j)
        list->setRowHidden(j + 1, hide && !drives[j]);  // row 0: "(none)"
}

}  // namespace rt::ui
