#pragma once
// Runs rigtransfer-cli (RT_CLI_PATH) as a user would, for the tests in tests/cli/.
#include <QProcess>
#include <QString>
#include <QStringList>

namespace rt::test {

struct CliRun {
    int code;  ///< exit code, -1 if the process crashed or timed out
    QString out, err;
};

inline CliRun runCli(const QStringList& args, int timeoutMs = 300000) {
    QProcess p;
    p.start(RT_CLI_PATH, args);
    p.waitForFinished(timeoutMs);
    return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1, QString::fromUtf8(p.readAllStandardOutput()),
            QString::fromUtf8(p.readAllStandardError())};
}

}  // namespace rt::test
