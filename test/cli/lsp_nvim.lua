-- Run by test_lsp_nvim.sh: Neovim's built-in LSP client, through editors/nvim's configuration,
-- on the shipped scripts. An unsaved edit gets its diagnostic, the fix clears it; hover and go to
-- definition answer, and formatting. Exits 0 when every check holds, else prints what failed and exits 1.
local bin, root = os.getenv('LABSEQ_BIN'), os.getenv('LABSEQ_SOURCE_DIR')
local failures = 0

local function fail(what)
  io.stderr:write('FAIL: ' .. what .. '\n')
  failures = failures + 1
end
local function check(cond, what) if not cond then fail(what) end end
-- A step the rest depends on: without it, stop here.
local function require_step(cond, what)
  if not cond then
    fail(what)
    vim.cmd('cquit 1')
  end
end

vim.opt.runtimepath:prepend(root .. '/editors/nvim')
vim.cmd('filetype on')
vim.cmd('syntax on')
require('labseq').setup({ cmd = { bin, 'lsp' }, root = root })

vim.cmd('edit ' .. root .. '/scripts/actions/UnparkCharger.seq')
local buf = vim.api.nvim_get_current_buf()
check(vim.bo[buf].filetype == 'seq', 'filetype is seq, not ' .. vim.bo[buf].filetype)
local attached = vim.wait(20000, function() return #vim.lsp.buf_get_clients(buf) > 0 end, 20)
require_step(attached, 'the labseq client attached')
local client = vim.lsp.buf_get_clients(buf)[next(vim.lsp.buf_get_clients(buf))]
require_step(vim.wait(20000, function() return client.initialized and not client.is_stopped() end, 20), 'the server initialized (' .. bin .. ' lsp)')

-- Line 4 is `  mobile forward -300mm`: drop the unit, without saving.
vim.api.nvim_buf_set_lines(buf, 3, 4, false, { '  mobile forward -300' })
local diags
check(vim.wait(20000, function()
  diags = vim.diagnostic.get(buf)
  return #diags > 0
end, 20), 'a diagnostic for the unsaved edit')
if diags and diags[1] then
  check(diags[1].message == 'a plain number where distance (a length) is expected: write it with a unit', 'diagnostic text: ' .. diags[1].message)
  check(diags[1].lnum == 3 and diags[1].col == 17, 'diagnostic place: ' .. diags[1].lnum .. ':' .. diags[1].col)
  check(diags[1].severity == vim.diagnostic.severity.ERROR, 'diagnostic severity')
end
vim.api.nvim_buf_set_lines(buf, 3, 4, false, { '  mobile forward -300mm' })
check(vim.wait(20000, function() return #vim.diagnostic.get(buf) == 0 end, 20), 'the fix clears the diagnostic')

local function request(method, line, character)
  local params = { textDocument = { uri = vim.uri_from_bufnr(buf) }, position = { line = line, character = character } }
  local replies = vim.lsp.buf_request_sync(buf, method, params, 20000)
  for _, r in pairs(replies or {}) do
    if r.result then return r.result end
  end
end

local hover = request('textDocument/hover', 3, 10)
check(hover and hover.contents.value:find('mobile forward <distance>', 1, true), 'hover shows the signature: ' .. vim.inspect(hover))

-- SampleManagement's `call UnparkCharger` leads to the action's file.
vim.cmd('edit ' .. root .. '/scripts/SampleManagement.seq')
buf = vim.api.nvim_get_current_buf()
check(vim.wait(20000, function() return #vim.lsp.buf_get_clients(buf) > 0 end, 20), 'attached to the second file')
local def = request('textDocument/definition', 2, 10)
if def and def[1] then def = def[1] end
check(def and def.uri and def.uri:find('/scripts/actions/UnparkCharger.seq$'), 'definition uri: ' .. vim.inspect(def))
check(def and def.range and def.range.start.line == 1 and def.range.start.character == 9, 'definition range: ' .. vim.inspect(def))
local hover2 = request('textDocument/hover', 2, 10)
check(hover2 and hover2.contents.value:find('REQUIRES holding=charger  CHANGES holding=false', 1, true), 'hover shows the summary: ' .. vim.inspect(hover2))

-- Formatting (labseq fmt's layout) through the client: the buffer changes, the file does not.
vim.api.nvim_buf_set_lines(buf, 2, 3, false, { '      call   UnparkCharger   ' })
local replies = vim.lsp.buf_request_sync(buf, 'textDocument/formatting',
  { textDocument = { uri = vim.uri_from_bufnr(buf) }, options = { tabSize = 4, insertSpaces = true } }, 20000)
local edits
for _, r in pairs(replies or {}) do edits = edits or r.result end
check(edits and #edits == 1, 'one formatting edit: ' .. vim.inspect(replies))
if edits then vim.lsp.util.apply_text_edits(edits, buf, 'utf-16') end
check(vim.api.nvim_buf_get_lines(buf, 2, 3, false)[1] == '  call UnparkCharger', 'formatted line: ' .. vim.inspect(vim.api.nvim_buf_get_lines(buf, 2, 3, false)))

vim.lsp.stop_client(vim.lsp.get_active_clients())
if failures == 0 then
  io.stderr:write('nvim lsp checks passed\n')
  vim.cmd('qall!')
else
  vim.cmd('cquit 1')
end
