// The sotlang extension: highlighting comes from the TextMate grammar (package.json); all the
// rest (diagnostics, quick fixes, hover, completion, definitions, references, symbols,
// formatting) from `sotlang lsp`, which this starts over stdio for the .sot files.
"use strict";

const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function serverOptions() {
  const command = vscode.workspace
    .getConfiguration("sotlang")
    .get("server.command", ["sotlang", "lsp"]);
  // No transport option: the client would add "--stdio", and `sotlang lsp` is stdio anyway.
  return { command: command[0], args: command.slice(1) };
}

async function start() {
  client = new LanguageClient("sotlang", "sotlang", serverOptions(), {
    documentSelector: [
      { scheme: "file", language: "sotlang" },
      { scheme: "untitled", language: "sotlang" },
    ],
  });
  await client.start();
}

async function activate(context) {
  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration(async (event) => {
      if (event.affectsConfiguration("sotlang.server.command")) {
        await deactivate();
        await start();
      }
    }),
  );
  await start();
}

async function deactivate() {
  if (client !== undefined) {
    const running = client;
    client = undefined;
    await running.stop();
  }
}

module.exports = { activate, deactivate };
