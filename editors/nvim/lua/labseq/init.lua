-- The labseq language server for Neovim's built-in LSP client (Neovim 0.7 or later):
--   require('labseq').setup({ cmd = { 'labseq', 'lsp' } })
-- starts `labseq lsp` for every buffer of filetype `seq` (ftdetect/seq.lua), one server per
-- database root: the nearest directory above the file that holds `scripts/` (the lab's database),
-- else the file's own directory. Options: cmd (default { 'labseq', 'lsp' }), root (a fixed root
-- directory instead of the search), on_attach (called as on_attach(client, bufnr)).
local M = {}

local clients = {}  -- root directory -> client id

local function find_root(file)
  local dir = vim.fn.fnamemodify(file, ':p:h')
  while true do
    if vim.fn.isdirectory(dir .. '/scripts') == 1 then return dir end
    local parent = vim.fn.fnamemodify(dir, ':h')
    if parent == dir then return vim.fn.fnamemodify(file, ':p:h') end
    dir = parent
  end
end

function M.attach(bufnr, opts)
  local root = opts.root or find_root(vim.api.nvim_buf_get_name(bufnr))
  local id = clients[root]
  if not id or not vim.lsp.get_client_by_id(id) then
    id = vim.lsp.start_client({
      name = 'labseq',
      cmd = opts.cmd or { 'labseq', 'lsp' },
      cmd_cwd = root,
      root_dir = root,
      on_attach = opts.on_attach,
    })
    clients[root] = id
  end
  if id then vim.lsp.buf_attach_client(bufnr, id) end
  return id
end

function M.setup(opts)
  opts = opts or {}
  local group = vim.api.nvim_create_augroup('labseq_lsp', { clear = true })
  vim.api.nvim_create_autocmd('FileType', {
    group = group,
    pattern = 'seq',
    callback = function(args) M.attach(args.buf, opts) end,
  })
end

return M
