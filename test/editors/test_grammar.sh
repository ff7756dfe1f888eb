#!/usr/bin/env bash
# The VS Code extension's TextMate grammar against its test files (written from the shipped
# scripts), with vscode-tmgrammar-test from the npm registry at the version package-lock.json
# pins. Runs in a copy under the build tree, so that node_modules stays out of the sources.
set -euo pipefail
src=$1 work=$2
if ! command -v npm >/dev/null; then
  echo "FAIL: npm not found; .ci/deps installs Debian's npm package" >&2
  exit 1
fi
rm -rf "$work/syntaxes" "$work/test"
mkdir -p "$work"
cp -r "$src/package.json" "$src/package-lock.json" "$src/syntaxes" "$src/test" "$work/"
cd "$work"
npm ci --no-audit --no-fund --loglevel=error
npx --no-install vscode-tmgrammar-test -g syntaxes/seq.tmLanguage.json 'test/*.seq'
