"""The internals of :mod:`mecanum.expressions`: an expression's tree and what is done with it.

* :mod:`~mecanum._expression.nodes` — the immutable tree, the whitelisted functions and
  constants, and the iterative walks over a tree;
* :mod:`~mecanum._expression.calculus` — exact differentiation with simplifying
  constructors;
* :mod:`~mecanum._expression.printing` — the Python-syntax text of a tree and its sympy form;
* :mod:`~mecanum._expression.program` — evaluation: a tree compiled to a register program
  run on numpy arrays;
* :mod:`~mecanum._expression.parser` — the safe parser: :func:`ast.parse`, the whitelist
  and the bounds on size and cost.

Nothing here evaluates text: the parser only builds a syntax tree and converts it.
The public API is :mod:`mecanum.expressions`.
"""
