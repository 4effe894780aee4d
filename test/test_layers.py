"""
The package's layering, read from the source: who may import whom.

Layers: mechanics → goal logic and sim → config → nodes → tools; inside the mechanics the
shared modules under the two kinds, the kinds under the error analysis, the verdicts and
the planning.  No module imports upward, no two modules import each other (directly or
round a circle, at the top or inside a function), and the mechanics never hides an import
of its own modules inside a function.
"""

import ast
import os

import pytest

ROOT = os.path.join(os.path.dirname(__file__), '..', 'impulse_ros')

#: Layer of each first-level part of the package; the other top-level modules are tools.
LAYERS = {'mechanics': 0, 'goal': 1, 'sim': 1, 'config': 2, 'nodes': 3}
TOOL = 4
#: Rank of each part of the mechanics: a module imports only strictly lower ranks, or its
#: own subpackage (symmetric, planar, scene; circles inside one are still refused).  A
#: non-symmetric object borrows a symmetric one's disc and plan type, never the other way.
MECHANICS = ['validate', 'geometry', 'striker', 'body', 'symmetric', 'errors', 'policy',
             'verdict', 'planar', 'planning', 'shapes', 'scene', '__init__']


def _modules():
    """Map dotted module name (without 'impulse_ros.') → source path, for the whole package."""
    out = {}
    for folder, _, files in os.walk(ROOT):
        for name in files:
            if name.endswith('.py'):
                path = os.path.join(folder, name)
                rel = os.path.relpath(path, ROOT)[:-3].split(os.sep)
                out['.'.join(rel)] = path
    return out


def _imports(name, path, modules):
    """Yield (imported module, inside a function?) for every impulse_ros import of a module."""
    package = name.split('.')[:-1] if not name.endswith('__init__') else name.split('.')[:-1]
    tree = ast.parse(open(path, encoding='utf-8').read())
    inner = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.Lambda))
             for n in ast.walk(f) if n is not f}
    for node in ast.walk(tree):
        if not isinstance(node, ast.ImportFrom):
            continue
        if node.level:
            base = package[:len(package) - node.level + 1]
            parts = base + (node.module.split('.') if node.module else [])
        elif node.module and node.module.split('.')[0] == 'impulse_ros':
            parts = node.module.split('.')[1:]
        else:
            continue
        for alias in node.names:    # `from . import validate` names a module, not a value
            full = '.'.join(parts + [alias.name])
            target = full if full in modules else '.'.join(parts)
            if target not in modules and target + '.__init__' in modules:
                target += '.__init__'
            if target:
                yield target, id(node) in inner


@pytest.fixture(scope='module')
def graph():
    modules = _modules()
    return {name: list(_imports(name, path, modules)) for name, path in modules.items()}


def _layer(name):
    head = name.split('.')[0]
    return LAYERS.get(head, TOOL)


def test_nothing_imports_upward(graph):
    """Every module, tools and config included, imports its own layer's or lower ones only."""
    for name, targets in graph.items():
        for target, _ in targets:
            same = target.split('.')[0] == name.split('.')[0]
            assert same or _layer(target) < _layer(name) or _layer(name) == TOOL, (
                f'{name} imports {target} (layer {_layer(target)} ≥ {_layer(name)})')


def test_mechanics_imports_in_rank_order(graph):
    """Inside the mechanics: shared modules below the kinds, the kinds below the analysis."""
    def rank(name):
        return MECHANICS.index(name.split('.')[1])
    for name, targets in graph.items():
        if not name.startswith('mechanics.') or name == 'mechanics.__init__':
            continue
        for target, _ in targets:
            if target == 'mechanics.__init__':
                pytest.fail(f'{name} imports from its own package root')
            kind = name.split('.')[1]
            if kind in ('symmetric', 'planar', 'scene') and target.split('.')[1] == kind:
                continue
            assert rank(target) < rank(name), f'{name} imports {target}, which ranks above it'


def test_no_import_circles(graph):
    """No module reaches itself through imports (Tarjan's strongly connected components)."""
    index, low, stack, on, circles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w, _ in graph.get(v, []):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            scc = []
            while True:
                w = stack.pop()
                on.discard(w)
                scc.append(w)
                if w == v:
                    break
            if len(scc) > 1:
                circles.append(sorted(scc))
    for v in list(graph):
        if v not in index:
            visit(v)
    assert circles == []


def test_mechanics_hides_no_import_in_a_function(graph):
    """An import inside a function is how a circle hides: the mechanics has none of its own."""
    hidden = [(name, target) for name, targets in graph.items() if name.startswith('mechanics')
              for target, inner in targets if inner]
    assert hidden == []


def test_the_graph_sees_known_imports(graph):
    """The reader of imports works: it sees what the modules are known to import."""
    assert ('mechanics.validate', False) in graph['mechanics.geometry']
    assert ('mechanics.body', False) in graph['mechanics.symmetric.sliding']
    assert any(t == 'mechanics.shapes' for t, _ in graph['goal.logic'])
    assert all(t != 'nodes.msgs' for t, _ in graph['mechanics.shapes'])


#: Optional extras: the tools' alone (the nodes, and all they rest on, run without them).
EXTRAS = ('matplotlib', 'dask', 'distributed', 'pyarrow')


def test_only_the_tools_import_the_optional_extras():
    for name, path in _modules().items():
        if _layer(name) == TOOL:
            continue
        tree = ast.parse(open(path, encoding='utf-8').read())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                heads = [a.name.split('.')[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                heads = [node.module.split('.')[0]]
            else:
                continue
            assert not set(heads) & set(EXTRAS), f'{name} imports {heads} (a tool-only extra)'
