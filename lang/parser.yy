// The .seq grammar. One statement a line; a statement is a command word and typed arguments.
// Error recovery is per line: a bad line is reported and parsing goes on with the next one; a
// block left open is closed by the lexer at the next declaration (lang/lexer.hpp).
%require "3.8"
%language "c++"
%skeleton "lalr1.cc"
%define api.namespace {labseq::lang}
%define api.parser.class {Parser}
%define api.value.type {labseq::lang::SemValue}
%define api.location.type {labseq::lang::Loc}
%define parse.error detailed
%define api.token.raw
%locations

%code requires {
#include "lang/ast.hpp"
namespace labseq::lang {
class Lexer;
class Diagnostics;
class AstBuilder;
// Semantic values are plain, trivially copied 16-byte data: the parser's stack moves one for
// every token and reduction. A name's or a quantity's location comes from the symbol's location.
struct SemValue {
  union {
    const char* textStart;  // NAME, STRING
    double number;          // QUANTITY, in SI units
  };
  uint32_t textLength;
  Dimension dim;
  bool plainZero;
  bool flag;                // opt_reasonability
  std::string_view text() const { return {textStart, textLength}; }
  void setText(std::string_view t) { textStart = t.data(); textLength = static_cast<uint32_t>(t.size()); }
};
}
}

%param { labseq::lang::Lexer& lexer }
%parse-param { labseq::lang::AstBuilder& b } { labseq::lang::Diagnostics& diags }

%code {
#include "lang/ast_builder.hpp"
#include "lang/diagnostics.hpp"
#include "lang/lexer.hpp"

// A rule's location is its first symbol's, underlined to the end of its last one on that line.
#define YYLLOC_DEFAULT(Cur, Rhs, N)                                                   \
  do {                                                                                \
    if (N) {                                                                          \
      (Cur) = YYRHSLOC(Rhs, 1);                                                       \
      const auto& last_ = YYRHSLOC(Rhs, N);                                           \
      if (last_.line == (Cur).line && last_.col >= (Cur).col)                         \
        (Cur).len = last_.col + last_.len - (Cur).col;                                \
    } else {                                                                          \
      (Cur) = YYRHSLOC(Rhs, 0);                                                       \
      (Cur).len = 0;                                                                  \
    }                                                                                 \
  } while (0)

namespace labseq::lang {
[[gnu::always_inline]] inline int yylex(SemValue* value, Loc* loc, Lexer& lexer) { return lexer.next(*value, *loc); }
}
using namespace labseq::lang;
namespace {
ast::Name N(const SemValue& v, const Loc& loc) { return ast::Name{v.text(), loc}; }
// The span from `first` to `last`, as YYLLOC_DEFAULT makes it for a whole rule.
Loc through(const Loc& first, const Loc& last) {
  Loc l = first;
  if (last.line == first.line && last.col >= first.col) l.len = last.col + last.len - first.col;
  return l;
}
ast::Quantity Q(const SemValue& v, const Loc& loc) { return ast::Quantity{v.number, v.dim, v.plainZero, loc}; }
}
}

%token END_OF_FILE 0 "end of file"
%token NEWLINE "end of line"
%token NAME "name"
%token STRING "string"
%token QUANTITY "number"
%token KW_ATTRIBUTE "attribute" KW_IN "in" KW_REASONABILITY "reasonability" KW_COLOR "color"
%token KW_TRSF "trsf" KW_DEVICE "device" KW_FUNCTION "function" KW_END "end" KW_RESTRICT "restrict"
%token LBRACE "{" RBRACE "}" LPAREN "(" RPAREN ")" LBRACKET "[" RBRACKET "]" COMMA ","
%token EQUALS "=" STAR "*" DOT "." COLON ":" LT "<" LE "<=" GT ">" GE ">="
%token INVALID "invalid input"
%token UNCLOSED "unclosed block"  // from the lexer: the `end` a block lacks (already reported)


%%

file: %empty | file item ;

item: NEWLINE
    | attribute_decl
    | color_decl
    | trsf_decl
    | device_decl
    | function_decl
    | KW_RESTRICT NAME args NEWLINE { b.restriction(N($2, @2)); }
    | error NEWLINE { b.abandonStatement(); yyerrok; }
    ;

attribute_decl: KW_ATTRIBUTE NAME KW_IN LBRACE { b.beginList(); } value_list RBRACE EQUALS NAME opt_reasonability NEWLINE
  { b.attribute(N($2, @2), N($9, @9), $10.flag); } ;

value_list: NAME { b.value(N($1, @1)); }
          | value_list COMMA NAME { b.value(N($3, @3)); } ;

opt_reasonability: %empty { $$.flag = false; } | KW_REASONABILITY { $$.flag = true; } ;

color_decl: KW_COLOR NAME NAME QUANTITY NEWLINE { b.color(N($2, @2), N($3, @3), Q($4, @4)); } ;

trsf_decl: KW_TRSF NAME EQUALS { b.beginList(); } quantities NEWLINE { b.trsf(N($2, @2), @$); } ;

quantities: QUANTITY { b.quantity(Q($1, @1)); }
          | quantities QUANTITY { b.quantity(Q($2, @2)); } ;

// A header with a syntax error still opens its block (error recovery at the end of its line):
// the body is checked, and the lexer can tell the block is open.
device_decl: device_head statements KW_END NEWLINE { b.endDevice(@3); }
           | device_head statements UNCLOSED { b.endDevice(@3); } ;

device_head: KW_DEVICE NAME NEWLINE { b.beginDevice(N($2, @2)); }
           | KW_DEVICE NAME error NEWLINE { b.beginDevice(N($2, @2)); yyerrok; }
           | KW_DEVICE error NEWLINE { b.beginDevice(ast::Name{{}, @1}); yyerrok; } ;

function_decl: function_head statements KW_END NEWLINE { b.endFunction(@3); }
             | function_head statements UNCLOSED { b.endFunction(@3); } ;

function_head: KW_FUNCTION NAME { b.beginList(); } opt_params NEWLINE { b.beginFunction(N($2, @2)); }
             | KW_FUNCTION NAME error NEWLINE { b.beginList(); b.beginFunction(N($2, @2), true); yyerrok; }
             | KW_FUNCTION error NEWLINE { b.beginList(); b.beginFunction(ast::Name{{}, @1}, true); yyerrok; } ;

opt_params: %empty | LPAREN RPAREN | LPAREN params RPAREN ;

params: param | params COMMA param ;

param: NAME COLON kind { b.param(N($1, @1), N($3, @3)); } ;

kind: NAME { $$ = $1; }
    | KW_TRSF { $$.setText("trsf"); }
    | KW_DEVICE { $$.setText("device"); }
    | KW_COLOR { $$.setText("color"); } ;

// A statement is a command word and its arguments, one a line. The grammar is kept flat (every
// argument reduces straight into `args`, every factor straight into `product`): each reduction
// is work for every line of every script.
statements: %empty
          | statements NEWLINE
          | statements NAME args NEWLINE { b.statement(N($2, @2)); }
          | statements error NEWLINE { b.abandonStatement(); yyerrok; } ;

args: %empty
    | args COMMA
    | args QUANTITY { b.argQuantity(Q($2, @2)); }
    | args NAME { b.argName(N($2, @2)); }
    | args product { b.argProduct(@2); }
    | args NAME EQUALS NAME { b.argAssign(N($2, @2), N($4, @4), through(@2, @4)); }
    | args NAME EQUALS QUANTITY { b.argAssignQuantity(N($2, @2), Q($4, @4), through(@2, @4)); }
    | args LBRACKET NAME clause_items RBRACKET { b.argClause($3.text(), through(@2, @5)); }
    | args LT { b.argCompare(ast::CmpOp::Less, @2); }
    | args LE { b.argCompare(ast::CmpOp::LessEq, @2); }
    | args GT { b.argCompare(ast::CmpOp::Greater, @2); }
    | args GE { b.argCompare(ast::CmpOp::GreaterEq, @2); }
    | args STRING { b.argString($2.text(), @2); } ;

// A bare name is an argument of its own (above); a product is anything longer: it starts with a
// dotted or inverted factor, or with a plain one that a `*` follows.
product: NAME DOT NAME { b.factor(N($1, @1), N($3, @3)); }
       | inverse
       | first_factor STAR NAME { b.factor(N($3, @3)); }
       | first_factor STAR NAME DOT NAME { b.factor(N($3, @3), N($5, @5)); }
       | first_factor STAR inverse
       | product STAR NAME { b.factor(N($3, @3)); }
       | product STAR NAME DOT NAME { b.factor(N($3, @3), N($5, @5)); }
       | product STAR inverse ;

first_factor: NAME { b.factor(N($1, @1)); } ;

// inv(a * b) is flattened to inv(b) * inv(a), so later stages only see single factors.
inverse: NAME LPAREN { b.beginInv(); } inverted RPAREN {
           if ($1.text() != "inv")
             diags.error(@1, "E-syntax", "unknown function '" + std::string($1.text()) + "' in a position equation; only inv(...) exists");
           b.endInv();
         } ;

inverted: first_factor | product ;

clause_items: %empty
            | clause_items COMMA NAME EQUALS QUANTITY { b.clauseItem(N($3, @3), Q($5, @5)); } ;

%%

void labseq::lang::Parser::error(const location_type& loc, const std::string& message) {
  if (lexer.takeInvalid()) return;
  // UNCLOSED is the lexer's (the last token declared, so the last one listed): nothing to write.
  static constexpr std::string_view kInternal = " or unclosed block";
  std::string text = message;
  if (auto at = text.find(kInternal); at != std::string::npos) text.erase(at, kInternal.size());
  diags.error(loc, "E-syntax", text);
}
