// The .seq grammar. One statement a line; a statement is a command word and typed arguments.
// Error recovery is per line: a bad line is reported and parsing goes on with the next one.
%require "3.8"
%language "c++"
%skeleton "lalr1.cc"
%define api.namespace {labseq::lang}
%define api.parser.class {Parser}
%define api.value.type {labseq::lang::SemValue}
%define api.location.type {labseq::lang::Loc}
%define parse.error detailed
%locations

%code requires {
#include "lang/ast.hpp"
namespace labseq::lang {
class Lexer;
class Diagnostics;
class AstBuilder;
// Semantic values are plain, trivially copied data: the parser's stack moves them by memcpy.
// A name's or a quantity's location comes from the symbol's location.
struct SemValue {
  std::string_view text;  // NAME, STRING
  double number;          // QUANTITY, in SI units
  Dimension dim;
  bool plainZero;
  bool flag;              // opt_reasonability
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
int yylex(SemValue* value, Loc* loc, Lexer& lexer) { return lexer.next(*value, *loc); }
}
using namespace labseq::lang;
namespace {
ast::Name N(const SemValue& v, const Loc& loc) { return ast::Name{v.text, loc}; }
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


%%

file: %empty | file item ;

item: NEWLINE
    | attribute_decl
    | color_decl
    | trsf_decl
    | device_decl
    | function_decl
    | KW_RESTRICT { b.beginRestrict(); } statement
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

device_decl: KW_DEVICE NAME NEWLINE { b.beginDevice(N($2, @2)); } statements KW_END NEWLINE { b.endDevice(@6); } ;

function_decl: KW_FUNCTION NAME { b.beginList(); } opt_params NEWLINE { b.beginFunction(N($2, @2)); } statements KW_END NEWLINE
  { b.endFunction(@8); } ;

opt_params: %empty | LPAREN RPAREN | LPAREN params RPAREN ;

params: param | params COMMA param ;

param: NAME COLON kind { b.param(N($1, @1), N($3, @3)); } ;

kind: NAME { $$ = $1; }
    | KW_TRSF { $$.text = "trsf"; }
    | KW_DEVICE { $$.text = "device"; }
    | KW_COLOR { $$.text = "color"; } ;

statements: %empty
          | statements NEWLINE
          | statements statement
          | statements error NEWLINE { b.abandonStatement(); yyerrok; } ;

statement: NAME { b.beginStatement(N($1, @1), @1); } args NEWLINE { b.endStatement(); } ;

args: %empty | args arg | args COMMA ;

arg: QUANTITY { b.argQuantity(Q($1, @1), @1); }
   | product { b.argProduct(@1); }
   | NAME EQUALS NAME { b.argAssign(N($1, @1), N($3, @3), @$); }
   | NAME EQUALS QUANTITY { b.argAssignQuantity(N($1, @1), Q($3, @3), @$); }
   | clause
   | LT { b.argCompare(ast::CmpOp::Less, @1); }
   | LE { b.argCompare(ast::CmpOp::LessEq, @1); }
   | GT { b.argCompare(ast::CmpOp::Greater, @1); }
   | GE { b.argCompare(ast::CmpOp::GreaterEq, @1); }
   | STRING { b.argString($1.text, @1); } ;

product: factor | product STAR factor ;

// inv(a * b) is flattened to inv(b) * inv(a), so later stages only see single factors.
factor: NAME { b.factor(N($1, @1)); }
      | NAME DOT NAME { b.factor(N($1, @1), N($3, @3)); }
      | NAME LPAREN { b.beginInv(); } product RPAREN {
          if ($1.text != "inv")
            diags.error(@1, "E-syntax", "unknown function '" + std::string($1.text) + "' in a position equation; only inv(...) exists");
          b.endInv();
        } ;

clause: LBRACKET NAME { b.beginClause(N($2, @2)); } clause_items RBRACKET { b.argClause(@$); } ;

clause_items: %empty
            | clause_items COMMA NAME EQUALS QUANTITY { b.clauseItem(N($3, @3), Q($5, @5)); } ;

%%

void labseq::lang::Parser::error(const location_type& loc, const std::string& message) {
  if (lexer.takeInvalid()) return;
  if (message.find("unexpected end of file") != std::string::npos) {
    diags.error(loc, "E-syntax", message + " (a function or device block is missing its 'end')");
    return;
  }
  diags.error(loc, "E-syntax", message);
}
