// Runs the Khronos glTF Validator (npm package gltf-validator) on each file given and prints one JSON line
// per file: {"file", "errors", "warnings", "infos", "messages": [{"code", "severity", "pointer"}]}.
// usage: node gltf_validate.js NODE_MODULES_DIR FILE...
const fs = require('fs');
const path = require('path');
const validator = require(path.join(process.argv[2], 'gltf-validator'));

async function validate(file) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
        uri: path.basename(file),
        maxIssues: 100,
        externalResourceFunction: (uri) =>
            new Promise((resolve, reject) => {
                fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
                    err ? reject(err.toString()) : resolve(new Uint8Array(data)));
            }),
    });
    const issues = report.issues;
    return {
        file,
        errors: issues.numErrors,
        warnings: issues.numWarnings,
        infos: issues.numInfos,
        messages: issues.messages.map((m) => ({code: m.code, severity: m.severity, pointer: m.pointer, message: m.message})),
    };
}

(async () => {
    let failed = false;
    for (const file of process.argv.slice(3)) {
        try {
            console.log(JSON.stringify(await validate(file)));
        } catch (e) {
            console.log(JSON.stringify({file, failure: String(e)}));
            failed = true;
        }
    }
    process.exit(failed ? 1 : 0);
})();
