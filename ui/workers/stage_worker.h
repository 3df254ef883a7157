#pragma once
// Runs one stage at a time off the GUI thread (a QThread per stage) on copies of its inputs.
#include <QElapsedTimer>
#include <QObject>
#include <atomic>
#include <functional>
#include <memory>

#include "core/progress.h"

class QThread;

namespace rt::ui {

/// A stage job: runs on a worker thread with a Progress, returns the function that applies its result
/// on the GUI thread (normally by pushing a command). It must only use the copies it captured.
using StageJob = std::function<std::function<void()>(const rt::Progress&)>;

/// Owns the cancel flag; relays progress by queued signal (at most 10 per second); ends in exactly one
/// of finished / failed / cancelled. Never touches the project itself.
class StageWorker : public QObject {
    Q_OBJECT
public:
    explicit StageWorker(QObject* parent = nullptr);
    ~StageWorker() override;

    /// Starts `job`; returns false if another stage is running.
    bool start(const QString& name, StageJob job);
    void cancel();
    bool isRunning() const { return m_running; }
    QString currentStage() const { return m_name; }
    /// Blocks (processing no events) until the running job has returned; for shutdown.
    void waitForDone();

signals:
    void started(const QString& stage);
    void progress(const QString& stage, double fraction, const QString& step);
    void finished(const QString& stage, double ms);
    void failed(const QString& stage, const QString& message);
    void cancelled(const QString& stage);

private:
    struct Outcome {
        std::function<void()> apply;
        QString error;
        bool cancelled = false;
    };
    /// On the GUI thread once the stage's thread has ended: one of finished / failed / cancelled.
    void conclude(const Outcome& o);
    QThread* m_thread = nullptr;
    std::shared_ptr<std::atomic<bool>> m_cancel;
    QString m_name;
    QElapsedTimer m_clock;
    bool m_running = false;
};

}  // namespace rt::ui
