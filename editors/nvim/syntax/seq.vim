" labseq sequence scripts (.seq): the same scopes as the VS Code grammar.
if exists('b:current_syntax') | finish | endif
syn match seqComment "#.*$"
syn region seqString start=+"+ skip=+\\"+ end=+"+ oneline
syn keyword seqDeclaration attribute color trsf device function restrict end in reasonability angle
syn keyword seqClause REQUIRES CHANGES CTRL ABORT TRANS ROT FREE FULL
syn match seqCommand "^\s*\zs[a-z][a-z0-9_]*"
syn match seqQuantity "[-+]\?\<\d\+\(\.\d*\)\?\([eE][-+]\?\d\+\)\?\(mm\|cm\|m\|deg\|rad\|ms\|s\|min\|Nm\|N\)\?\>"
syn match seqContinuation "\\$"
hi def link seqComment Comment
hi def link seqString String
hi def link seqDeclaration Keyword
hi def link seqClause Constant
hi def link seqCommand Statement
hi def link seqQuantity Number
hi def link seqContinuation Special
let b:current_syntax = 'seq'
