-- .seq files are labseq sequence scripts (filetype `seq`).
vim.cmd([[autocmd BufRead,BufNewFile *.seq setfiletype seq]])
