// Starts `labseq lsp` for .seq files through vscode-languageclient (stdio). The server takes the
// workspace folder's scripts/ and stdlib/ as the database, or the roots of labseq.databaseRoots.
const vscode = require('vscode');
const { LanguageClient } = require('vscode-languageclient/node');

let client;

function activate() {
  const config = vscode.workspace.getConfiguration('labseq');
  const args = ['lsp'];
  for (const root of config.get('databaseRoots', [])) args.push('--db', root);
  const folder = vscode.workspace.workspaceFolders && vscode.workspace.workspaceFolders[0];
  const server = { command: config.get('path', 'labseq'), args, options: folder ? { cwd: folder.uri.fsPath } : {} };
  client = new LanguageClient('labseq', 'labseq', server, { documentSelector: [{ scheme: 'file', language: 'seq' }] });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
