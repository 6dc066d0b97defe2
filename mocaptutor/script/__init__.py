"""The script language of the simple motion processor: parser, commands, expressions, lint."""
from .commands import AngleOutput, Command, Joint, Lint, Param, Script
from .expr import Expr, parse_expr
from .parser import as_script, load_script, parse_script
from .lint import lint

__all__ = ["parse_script", "load_script", "as_script", "lint", "Script", "Command", "Joint", "AngleOutput", "Param",
           "Lint", "Expr", "parse_expr"]
