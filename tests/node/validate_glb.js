// Validates one .glb with the Khronos glTF validator and prints its report's
// JSON on stdout (io_writers_test.cpp reads the issue counts and the info).
const fs = require('fs');
const validator = require('gltf-validator');

const file = process.argv[2];
validator.validateBytes(new Uint8Array(fs.readFileSync(file)), { uri: file, maxIssues: 100 })
    .then((report) => { console.log(JSON.stringify(report)); })
    .catch((error) => { console.error('validator failed: ' + error); process.exit(2); });
