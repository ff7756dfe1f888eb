// The .seq grammar. One statement a line; a statement is a command word and typed arguments.
// Error recovery is per line: a bad line is reported and parsing goes on with the next one.
%require "3.8"
%language "c++"
%skeleton "lalr1.cc"
%define api.namespace {labseq::lang}
%define api.parser.class {Parser}
%define api.value.type variant
%define api.token.constructor
%define api.location.type {labseq::lang::Loc}
%define parse.error detailed
%locations

%code requires {
#include "lang/ast.hpp"
namespace labseq::lang { class Lexer; class Diagnostics; }
}

%param { labseq::lang::Lexer& lexer }
%parse-param { labseq::lang::ast::File& out } { labseq::lang::Diagnostics& diags }

%code {
#include "lang/lexer.hpp"
#include "lang/diagnostics.hpp"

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
Parser::symbol_type yylex(Lexer& lexer) { return lexer.next(); }
}
using namespace labseq::lang;
}

%token END_OF_FILE 0 "end of file"
%token NEWLINE "end of line"
%token <std::string_view> NAME "name"
%token <std::string_view> STRING "string"
%token <labseq::lang::ast::Quantity> QUANTITY "number"
%token KW_ATTRIBUTE "attribute" KW_IN "in" KW_REASONABILITY "reasonability" KW_COLOR "color"
%token KW_TRSF "trsf" KW_DEVICE "device" KW_FUNCTION "function" KW_END "end" KW_RESTRICT "restrict"
%token LBRACE "{" RBRACE "}" LPAREN "(" RPAREN ")" LBRACKET "[" RBRACKET "]" COMMA ","
%token EQUALS "=" STAR "*" DOT "." COLON ":" LT "<" LE "<=" GT ">" GE ">="
%token INVALID "invalid input"

%type <labseq::lang::ast::Name> name kind
%type <std::vector<labseq::lang::ast::Name>> value_list
%type <bool> opt_reasonability
%type <std::vector<labseq::lang::ast::Quantity>> quantities
%type <std::vector<labseq::lang::ast::Statement>> statements
%type <labseq::lang::ast::Statement> statement
%type <std::vector<labseq::lang::ast::Arg>> args
%type <labseq::lang::ast::Arg> arg clause
%type <std::vector<labseq::lang::ast::Factor>> product factor
%type <std::vector<labseq::lang::ast::Assign>> clause_items
%type <std::vector<labseq::lang::ast::Param>> opt_params params
%type <labseq::lang::ast::Param> param

%%

file: %empty | file item ;

item: NEWLINE
    | attribute_decl
    | color_decl
    | trsf_decl
    | device_decl
    | function_decl
    | KW_RESTRICT statement { out.restrictions.push_back(std::move($2)); }
    | error NEWLINE { yyerrok; }
    ;

name: NAME { $$ = ast::Name{$1, @1}; } ;

attribute_decl: KW_ATTRIBUTE name KW_IN LBRACE value_list RBRACE EQUALS name opt_reasonability NEWLINE
  { out.attributes.push_back(ast::AttributeDecl{$2, std::move($5), $8, $9}); } ;

value_list: name { $$.push_back($1); }
          | value_list COMMA name { $$ = std::move($1); $$.push_back($3); } ;

opt_reasonability: %empty { $$ = false; } | KW_REASONABILITY { $$ = true; } ;

color_decl: KW_COLOR name name QUANTITY NEWLINE
  { out.colors.push_back(ast::ColorDecl{$2, $3, $4}); } ;

trsf_decl: KW_TRSF name EQUALS quantities NEWLINE
  { out.trsfs.push_back(ast::TrsfDecl{$2, std::move($4), @$}); } ;

quantities: QUANTITY { $$.push_back($1); }
          | quantities QUANTITY { $$ = std::move($1); $$.push_back($2); } ;

device_decl: KW_DEVICE name NEWLINE statements KW_END NEWLINE
  { out.devices.push_back(ast::DeviceDecl{$2, std::move($4), @5}); } ;

function_decl: KW_FUNCTION name opt_params NEWLINE statements KW_END NEWLINE
  { out.functions.push_back(ast::FunctionDecl{$2, std::move($3), std::move($5), @6}); } ;

opt_params: %empty {}
          | LPAREN RPAREN {}
          | LPAREN params RPAREN { $$ = std::move($2); } ;

params: param { $$.push_back($1); }
      | params COMMA param { $$ = std::move($1); $$.push_back($3); } ;

param: name COLON kind { $$ = ast::Param{$1, $3}; } ;

kind: name { $$ = $1; }
    | KW_TRSF { $$ = ast::Name{"trsf", @1}; }
    | KW_DEVICE { $$ = ast::Name{"device", @1}; }
    | KW_COLOR { $$ = ast::Name{"color", @1}; } ;

statements: %empty {}
          | statements NEWLINE { $$ = std::move($1); }
          | statements statement { $$ = std::move($1); $$.push_back(std::move($2)); }
          | statements error NEWLINE { $$ = std::move($1); yyerrok; } ;

statement: name args NEWLINE { $$ = ast::Statement{$1, std::move($2), @1}; } ;

args: %empty {}
    | args arg { $$ = std::move($1); $$.push_back(std::move($2)); }
    | args COMMA { $$ = std::move($1); } ;

arg: QUANTITY { $$.type = ast::ArgType::Quantity; $$.qty = $1; $$.loc = @1; }
   | product { $$.type = ast::ArgType::Product; $$.factors = std::move($1); $$.loc = @1; }
   | name EQUALS name { $$.type = ast::ArgType::Assign; $$.assign.key = $1; $$.assign.valueName = $3; $$.loc = @$; }
   | name EQUALS QUANTITY { $$.type = ast::ArgType::Assign; $$.assign.key = $1; $$.assign.valueQty = $3; $$.assign.isQuantity = true; $$.loc = @$; }
   | clause { $$ = std::move($1); }
   | LT { $$.type = ast::ArgType::Compare; $$.cmp = ast::CmpOp::Less; $$.loc = @1; }
   | LE { $$.type = ast::ArgType::Compare; $$.cmp = ast::CmpOp::LessEq; $$.loc = @1; }
   | GT { $$.type = ast::ArgType::Compare; $$.cmp = ast::CmpOp::Greater; $$.loc = @1; }
   | GE { $$.type = ast::ArgType::Compare; $$.cmp = ast::CmpOp::GreaterEq; $$.loc = @1; }
   | STRING { $$.type = ast::ArgType::String; $$.text = $1; $$.loc = @1; } ;

product: factor { $$ = std::move($1); }
       | product STAR factor { $$ = std::move($1); $$.insert($$.end(), $3.begin(), $3.end()); } ;

// inv(a * b) is flattened here to inv(b) * inv(a), so later stages only see single factors.
factor: name { $$.push_back(ast::Factor{$1, {}, false}); }
      | name DOT name { $$.push_back(ast::Factor{$1, $3, false}); }
      | name LPAREN product RPAREN {
          if ($1.text != "inv") {
            diags.error(@1, "E-syntax", "unknown function '" + std::string($1.text) + "' in a position equation; only inv(...) exists");
          }
          $$.reserve($3.size());
          for (auto it = $3.rbegin(); it != $3.rend(); ++it) { auto f = *it; f.inverse = !f.inverse; $$.push_back(f); }
        } ;

clause: LBRACKET name clause_items RBRACKET
  { $$.type = ast::ArgType::Clause; $$.clauseHead = $2; $$.clauseItems = std::move($3); $$.loc = @$; } ;

clause_items: %empty {}
            | clause_items COMMA name EQUALS QUANTITY
              { $$ = std::move($1); ast::Assign a; a.key = $3; a.valueQty = $5; a.isQuantity = true; $$.push_back(a); } ;

%%

void labseq::lang::Parser::error(const location_type& loc, const std::string& message) {
  if (lexer.takeInvalid()) return;
  if (message.find("unexpected end of file") != std::string::npos) {
    diags.error(loc, "E-syntax", message + " (a function or device block is missing its 'end')");
    return;
  }
  diags.error(loc, "E-syntax", message);
}
