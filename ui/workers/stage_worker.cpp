#include "ui/workers/stage_worker.h"

#include <QPointer>
#include <QThread>
#include <chrono>
#include <mutex>
#include <new>

#include "core/error.h"

namespace rt::ui {

StageWorker::StageWorker(QObject* parent) : QObject(parent) {}

StageWorker::~StageWorker() {
    cancel();
    waitForDone();
    delete m_thread;
}

bool StageWorker::start(const QString& name, StageJob job) {
    if (m_running) return false;
    m_running = true;
    m_name = name;
    m_cancel = std::make_shared<std::atomic<bool>>(false);
    m_clock.start();
    if (m_thread) {  // the previous stage's thread, ended (its result has been concluded)
        m_thread->wait();
        delete m_thread;
        m_thread = nullptr;
    }
    // Progress comes from the worker thread; throttle there, deliver queued on the GUI thread.
    QPointer<StageWorker> self(this);
    auto lastEmit = std::make_shared<std::atomic<long long>>(0);
    auto sink = [self, name, lastEmit](double f, std::string_view step) {
        using namespace std::chrono;
        const long long now = duration_cast<milliseconds>(steady_clock::now().time_since_epoch()).count();
        long long prev = lastEmit->load();
        if (f < 1.0 && now - prev < 100) return;
        if (!lastEmit->compare_exchange_strong(prev, now)) return;
        const QString s = QString::fromUtf8(step.data(), static_cast<int>(step.size()));
        QObject* target = self.data();
        if (!target) return;  // the worker is gone (window closing); the job still ends normally
        QMetaObject::invokeMethod(
            target, [self, name, f, s] { if (self) emit self->progress(name, f, s); }, Qt::QueuedConnection);
    };
    rt::Progress progress(sink, m_cancel.get());
    auto cancelFlag = m_cancel;  // keeps the flag alive for the job
    auto outcome = std::make_shared<Outcome>();
    m_thread = QThread::create([job = std::move(job), progress, cancelFlag, outcome] {
        Outcome& o = *outcome;
        try {
            o.apply = job(progress);
            if (cancelFlag->load()) o.cancelled = true;
        } catch (const rt::Cancelled&) {
            o.cancelled = true;
        } catch (const std::bad_alloc&) {
            o.error = QStringLiteral("not enough memory");
        } catch (const std::exception& e) {
            o.error = QString::fromUtf8(e.what());
            if (o.error.isEmpty()) o.error = QStringLiteral("unknown error");
        } catch (...) {
            o.error = QStringLiteral("unknown error");
        }
    });
    m_thread->setObjectName(QStringLiteral("stage: ") + name);
    // Queued onto the GUI thread (this object's): the thread has run the job to its end.
    connect(m_thread, &QThread::finished, this, [this, outcome] { conclude(*outcome); });
    m_thread->start();
    emit started(name);
    return true;
}

void StageWorker::conclude(const Outcome& o) {
    const QString name = m_name;
    const double ms = static_cast<double>(m_clock.nsecsElapsed()) / 1e6;
    m_running = false;
    // Cancel pressed before the result reached the GUI thread: drop it, the user asked to stop.
    if (o.cancelled || (m_cancel && m_cancel->load())) {
        emit cancelled(name);
    } else if (!o.error.isEmpty()) {
        emit failed(name, o.error);
    } else {
        if (o.apply) o.apply();
        emit finished(name, ms);
    }
}

void StageWorker::cancel() {
    if (m_cancel) m_cancel->store(true);
}

void StageWorker::waitForDone() {
    if (m_thread) m_thread->wait();
}

}  // namespace rt::ui
