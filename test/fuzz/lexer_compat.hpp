#pragma once
// One token of the lexer, whichever of its two interfaces is built: the variant one
// (`Parser::symbol_type next()`) or the plain one (`int next(SemValue&, Loc&)`).
// Returns false at end of file; sets `loc` to the token's location.
#include <utility>

#include "lang/lexer.hpp"

namespace labseq::fuzz {

template <class R, class C, class A, class B>
std::pair<A, B> lexerNextArgs(R (C::*)(A&, B&));

template <class L>
bool nextToken(L& lexer, lang::Loc& loc) {
  if constexpr (requires { lexer.next().kind(); }) {
    auto tok = lexer.next();
    loc = tok.location;
    return tok.kind() != decltype(tok.kind())(0);  // symbol 0 is the end of file
  } else {
    using Args = decltype(lexerNextArgs(&L::next));
    typename Args::first_type value{};
    return lexer.next(value, loc) != 0;  // token 0 is END_OF_FILE
  }
}

}  // namespace labseq::fuzz
