"""Package-level guarantees: a ROS-free core, a consistent shipped config, a valid package.xml."""

import os
import subprocess
import sys

from impulse_ros import config
import yaml

ROOT = os.path.join(os.path.dirname(__file__), '..')


def test_mechanics_core_does_not_import_ros():
    code = (
        'import sys, impulse_ros.mechanics, impulse_ros.config, impulse_ros.goal, '
        'impulse_ros.sim, impulse_ros.virtual_table; '
        'bad = sorted(m for m in sys.modules if m.split(".")[0] in ("rclpy", '
        '"rcl_interfaces", "geometry_msgs")); '
        'print(",".join(bad)); sys.exit(1 if bad else 0)'
    )
    proc = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, f'ROS modules imported by the core: {proc.stdout}'


LAYERS = {'mechanics': 0, 'goal': 1, 'sim': 1, 'config': 2, 'nodes': 3}


def _imports(path):
    """impulse_ros subpackages a module imports (relative imports resolved)."""
    import ast
    rel = os.path.relpath(path, os.path.join(ROOT, 'impulse_ros')).split(os.sep)
    out = set()
    for node in ast.walk(ast.parse(open(path, encoding='utf-8').read())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = rel[:-node.level] if node.level <= len(rel) - 1 else []
                parts = base + (node.module.split('.') if node.module else [])
            elif node.module and node.module.startswith('impulse_ros'):
                parts = node.module.split('.')[1:]
            else:
                continue
            out.add(parts[0] if parts else '')
    return out


def test_nothing_imports_upward():
    """Layers import downward only: mechanics, goal logic and sim, config, nodes, tools."""
    for layer in ('mechanics', 'goal', 'sim', 'nodes'):
        folder = os.path.join(ROOT, 'impulse_ros', layer)
        for name in os.listdir(folder):
            if not name.endswith('.py'):
                continue
            for target in _imports(os.path.join(folder, name)) - {layer}:
                level = LAYERS.get(target, 4)   # anything else is a tool
                assert level < LAYERS[layer], f'{layer}/{name} imports {target}'


def test_shipped_yaml_has_only_declared_parameters():
    with open(os.path.join(ROOT, 'config', 'impulse_ros.yaml')) as fh:
        doc = yaml.safe_load(fh)
    flat = {}
    config._flatten(doc['/**']['ros__parameters'], '', flat)
    declared = {s.name for s in config.OBJECT + config.PLANNER + config.SIM + config.SCENE}
    assert set(flat) == declared, (set(flat) - declared, declared - set(flat))
    values = config.load_yaml(os.path.join(ROOT, 'config', 'impulse_ros.yaml'))
    for spec in config.OBJECT + config.PLANNER + config.SIM + config.SCENE:
        assert spec.check(values[spec.name]) is None


def test_package_xml_parses_with_catkin_pkg():
    from catkin_pkg.package import parse_package

    pkg = parse_package(os.path.join(ROOT, 'package.xml'))
    assert pkg.name == 'impulse_ros' and pkg.package_format == 3
    assert pkg.get_build_type() == 'ament_python'
    deps = {d.name for d in pkg.exec_depends}
    assert {
        'rclpy',
        'geometry_msgs',
        'nav_msgs',
        'diagnostic_msgs',
        'visualization_msgs',
        'python3-numpy',
        'python3-scipy',
    } <= deps
