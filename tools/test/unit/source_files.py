"""Reading the workspace's source as text, for the checks of tools/test/unit (no import of it):
which files are Python and what each imports."""
import ast
import os

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', '..'))
SKIP_DIRS = {'build', 'devel', 'install', 'out', '.git', '.venv', '__pycache__'}


def is_python(path):
    """A .py file, or an executable script whose first line names python (the nodes' entry points)."""
    if path.endswith('.py'):
        return True
    if os.path.splitext(path)[1] or not os.access(path, os.X_OK):
        return False
    with open(path, 'rb') as f:
        return b'python' in f.readline()


def python_files():
    out = []
    for d, dirs, files in os.walk(ROOT):
        dirs[:] = sorted(x for x in dirs if x not in SKIP_DIRS)
        out.extend(os.path.join(d, f) for f in sorted(files) if is_python(os.path.join(d, f)))
    return out


def imports(path):
    """Top-level names of the absolute imports of a file."""
    with open(path) as f:
        tree = ast.parse(f.read(), path)
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name.split('.')[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split('.')[0])
    return names
