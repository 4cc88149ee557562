"""Let mutmut 3 mutate the public functions decorated with ``@api_checks(...)``.

mutmut 3 skips every decorated function (``mutmut/mutation/file_mutation.py``: "ignore decorated
functions"), so the bodies of ``monte_carlo``, ``fit``, ``frequency_response``, ``modes``,
``exposure``, ``sensitivity``, ... were never mutated once they got their ``@api_checks``. In the
*scratch copy* that ``tools/mutation.sh`` makes (never in the repository), this rewrites each
top-level ``@api_checks(ARGS)`` + ``def NAME(`` as a plain ``def NAME(`` and appends
``NAME = api_checks(ARGS)(NAME)`` at the end of the module (other decorators of the same
function too, in their order: ``NAME = locked_checkpoint(api_checks(ARGS)(NAME))``): the same checks run on every call,
and mutmut's trampoline sits inside them.

    python tools/mutmut_undecorate.py FILE...
"""

from __future__ import annotations

import ast
import sys


def _is_api_checks(node: ast.expr) -> bool:
    target = node.func if isinstance(node, ast.Call) else node
    return isinstance(target, ast.Name) and target.id == "api_checks"


def undecorate(text: str) -> tuple[str, list[str]]:
    """The module text without the decorators, and the names rewrapped at its end.

    A top-level function with ``@api_checks(...)`` among its decorators loses *all* of them
    (mutmut skips a function with any decorator, e.g. ``fit``'s ``@locked_checkpoint`` above
    its ``@api_checks``); they are applied in the same order after the module's last line:
    ``@a`` over ``@b`` over ``def f`` becomes ``f = a(b(f))``.
    """
    lines = text.splitlines(keepends=True)
    drop: set[int] = set()
    tail: list[str] = []
    for node in ast.parse(text).body:
        if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        if not any(_is_api_checks(d) for d in node.decorator_list):
            continue
        wrapped = node.name
        for dec in reversed(node.decorator_list):
            wrapped = f"{ast.get_source_segment(text, dec)}({wrapped})"
            drop.update(range(dec.lineno - 1, (dec.end_lineno or dec.lineno)))
        tail.append(f"{node.name} = {wrapped}")
    if not tail:
        return text, []
    new = "".join(line for i, line in enumerate(lines) if i not in drop)
    return new.rstrip("\n") + "\n\n\n" + "\n".join(tail) + "\n", [t.split(" = ")[0] for t in tail]


def main(paths: list[str]) -> int:
    for path in paths:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
        new, names = undecorate(text)
        if names:
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(new)
            print(f"{path}: {', '.join(names)} undecorated for mutmut", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
