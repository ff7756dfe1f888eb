#!/usr/bin/env bash
# Neovim's built-in LSP client against `labseq lsp` (lsp_nvim.lua). Neovim is a CI dependency
# (.ci/deps): a missing nvim fails the test, it does not skip it.
set -euo pipefail
bin=$1 root=$2
if ! command -v nvim >/dev/null; then
  echo "FAIL: nvim not found; .ci/deps installs Debian's neovim package" >&2
  exit 1
fi
export LABSEQ_BIN=$bin LABSEQ_SOURCE_DIR=$root
# -n: no swap file next to the shipped scripts; -u NONE -i NONE: no user configuration or shada.
timeout 120 nvim --headless -n -u NONE -i NONE -c "luafile $root/test/cli/lsp_nvim.lua" </dev/null
