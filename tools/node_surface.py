#!/usr/bin/env python3
"""What each node of the workspace reads and offers, found in its code (no ROS needed).

doc/nodes.md documents every node; tools/test/unit/test_docs.py compares it with what this
module finds, so that the reference cannot drift from the code:

- the executables: every file in a ``nodes/`` folder under ``src/``, named as ``rosrun`` names
  it; each one's Python module is the ``from X import main`` (or ``import X`` ... ``X.main()``)
  of its entry script, looked up by module name among the Python packages under ``src/**/src/``
  (never by the ROS package that holds it: executables move between packages);
- the private parameters each node reads: ``rospy.get_param`` / ``has_param`` of ``'~name'``;
  of ``'~' + key`` (or ``'~%s' % key``) where ``key`` runs over a table (``DEFAULTS.items()``,
  a tuple of names); through a getter (``check_params(lambda name, default:
  rospy.get_param('~' + name, default))``: the names the helper asks the getter for); and of the
  whole private namespace (``rospy.get_param('~')``) checked against a table of known names
  passed by the caller (``read_private_config(config.KNOWN, ...)``);
- the topics and services it creates: ``rospy.Publisher``, ``Subscriber``, ``Service``,
  ``ServiceProxy`` (and ``tf2_ros.TransformBroadcaster``: ``/tf``), with the names written in
  the code; a part that only a caller knows (an agent's name) becomes ``<>``.

The code scanned for a node is its module and, transitively, every function and class of the
workspace that code refers to. Defaults of a function's arguments and local variables assigned
once are used for names only in the node's own module (elsewhere the caller sets them).

    /usr/bin/python3 tools/node_surface.py [EXECUTABLE ...]    # print what was found
"""
import ast
import glob
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
UNKNOWN = object()       # a value the scan cannot know
NODEFAULT = object()     # a parameter read with no default (or named in a table without one)
PLACEHOLDER = '<>'       # the part of a name that a caller gives (an agent's name)

KINDS = {'Publisher': 'pub', 'Subscriber': 'sub', 'Service': 'srv', 'ServiceProxy': 'call'}
PARAM_CALLS = ('get_param', 'has_param', 'search_param')


# --- finding executables and modules ---------------------------------------------------------

def executables(root=ROOT):
    """{executable name: path of its entry script}: every file in a nodes/ folder under src/."""
    out = {}
    for path in sorted(glob.glob(os.path.join(root, 'src', '**', 'nodes', '*'), recursive=True)):
        if os.path.isfile(path) and '/build/' not in path:
            out[os.path.basename(path)] = path
    return out


def python_modules(root=ROOT):
    """{dotted module name: file} of every Python package under src/**/src/."""
    out = {}
    for init in glob.glob(os.path.join(root, 'src', '**', 'src', '*', '__init__.py'), recursive=True):
        pkg_dir = os.path.dirname(init)
        pkg = os.path.basename(pkg_dir)
        out[pkg] = init
        for f in glob.glob(os.path.join(pkg_dir, '*.py')):
            stem = os.path.splitext(os.path.basename(f))[0]
            if stem != '__init__':
                out['%s.%s' % (pkg, stem)] = f
    return out


def entry_module(script):
    """The dotted name of the module whose main() the entry script runs, or None when the
    script holds its own main()."""
    tree = ast.parse(open(script).read(), script)
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and any(a.name == 'main' for a in node.names):
            return node.module
        if isinstance(node, ast.Import):
            imported.update(a.name for a in node.names)
    for node in ast.walk(tree):   # import X ... X.main()
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == 'main':
            dotted = _dotted(node.func.value)
            if dotted in imported:
                return dotted
    return None


def _dotted(expr):
    if isinstance(expr, ast.Name):
        return expr.id
    if isinstance(expr, ast.Attribute):
        base = _dotted(expr.value)
        return base and base + '.' + expr.attr
    return None


# --- modules and static evaluation ------------------------------------------------------------

class Module:
    """A parsed file: its imports, top-level assignments, functions and classes."""

    def __init__(self, name, path, registry):
        self.name, self.path, self.registry = name, path, registry
        self.tree = ast.parse(open(path).read(), path)
        self.parent = {}
        for node in ast.walk(self.tree):
            for child in ast.iter_child_nodes(node):
                self.parent[child] = node
        self.imports, self.assigns, self.defs = {}, {}, {}
        package = name if path.endswith('__init__.py') else name.rpartition('.')[0]
        for node in self.tree.body:
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.asname:
                        self.imports[a.asname] = ('module', a.name)
                    else:
                        self.imports[a.name.split('.')[0]] = ('module', a.name.split('.')[0])
            elif isinstance(node, ast.ImportFrom):
                mod = node.module or ''
                if node.level:
                    mod = package + ('.' + mod if mod else '')
                for a in node.names:
                    self.imports[a.asname or a.name] = ('from', mod, a.name)
            elif isinstance(node, ast.Assign):
                for t in node.targets:
                    if isinstance(t, ast.Name):
                        self.assigns[t.id] = node.value
                    elif isinstance(t, ast.Tuple) and isinstance(node.value, ast.Tuple) \
                            and len(t.elts) == len(node.value.elts):
                        for name, value in zip(t.elts, node.value.elts):
                            if isinstance(name, ast.Name):
                                self.assigns[name.id] = value
            elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                self.defs[node.name] = node

    def lookup(self, name):
        """What a top-level name is: ('value', module, expr), ('def', module, node),
        ('module', Module or None), or None."""
        if name in self.defs:
            return ('def', self, self.defs[name])
        if name in self.assigns:
            return ('value', self, self.assigns[name])
        imp = self.imports.get(name)
        if imp is None:
            return None
        if imp[0] == 'module':
            return ('module', self.registry.module(imp[1]))
        _, mod, attr = imp
        sub = self.registry.module(mod + '.' + attr)
        if sub is not None:
            return ('module', sub)
        owner = self.registry.module(mod)
        return owner.lookup(attr) if owner is not None else None


class Registry:
    def __init__(self, root=ROOT):
        self.files = python_modules(root)
        self.cache = {}

    def module(self, dotted):
        if dotted not in self.files:
            return None
        if dotted not in self.cache:
            self.cache[dotted] = Module(dotted, self.files[dotted], self)
        return self.cache[dotted]

    def script(self, path):
        key = 'script:' + path
        if key not in self.cache:
            self.cache[key] = Module(os.path.basename(path), path, self)
        return self.cache[key]


def resolve(mod, expr):
    """What ``expr`` (a Name or Attribute in ``mod``) refers to, as Module.lookup does."""
    if isinstance(expr, ast.Name):
        return mod.lookup(expr.id)
    if isinstance(expr, ast.Attribute):
        base = resolve(mod, expr.value)
        if base and base[0] == 'module' and base[1] is not None:
            return base[1].lookup(expr.attr)
    return None


def evaluate(mod, expr, env=None):
    """The value of a constant expression (literals, module constants, their sums and
    subscripts), or UNKNOWN. ``env``: {local name: value}."""
    env = env or {}
    if isinstance(expr, ast.Constant):
        return expr.value
    if isinstance(expr, ast.UnaryOp) and isinstance(expr.op, ast.USub):
        v = evaluate(mod, expr.operand, env)
        return -v if isinstance(v, (int, float)) and not isinstance(v, bool) else UNKNOWN
    if isinstance(expr, (ast.Tuple, ast.List)):
        vals = [evaluate(mod, e, env) for e in expr.elts]
        if any(v is UNKNOWN for v in vals):
            return UNKNOWN
        return tuple(vals) if isinstance(expr, ast.Tuple) else vals
    if isinstance(expr, ast.Dict):
        out = {}
        for k, v in zip(expr.keys, expr.values):
            if k is None:
                inner = evaluate(mod, v, env)
                if not isinstance(inner, dict):
                    return UNKNOWN
                out.update(inner)
            else:
                kv = evaluate(mod, k, env)
                if kv is UNKNOWN:
                    return UNKNOWN
                out[kv] = evaluate(mod, v, env)
        return out
    if isinstance(expr, ast.Call) and isinstance(expr.func, ast.Name) and expr.func.id == 'dict' \
            and not expr.args:
        return {k.arg: evaluate(mod, k.value, env) for k in expr.keywords if k.arg}
    if isinstance(expr, ast.Name) and expr.id in env:
        return env[expr.id]
    if isinstance(expr, ast.Name) and expr.id in ('True', 'False', 'None'):
        return {'True': True, 'False': False, 'None': None}[expr.id]
    if isinstance(expr, (ast.Name, ast.Attribute)):
        what = resolve(mod, expr)
        if what and what[0] == 'value':
            return evaluate(what[1], what[2])
        return UNKNOWN
    if isinstance(expr, ast.BinOp):
        left, right = evaluate(mod, expr.left, env), evaluate(mod, expr.right, env)
        if left is UNKNOWN or right is UNKNOWN:
            return UNKNOWN
        try:
            if isinstance(expr.op, ast.Add):
                return left + right
            if isinstance(expr.op, ast.Mod) and isinstance(left, str):
                return left % right
            if isinstance(expr.op, ast.Mult):
                return left * right
        except (TypeError, ValueError):
            return UNKNOWN
    if isinstance(expr, ast.Subscript):
        base = evaluate(mod, expr.value, env)
        key = evaluate(mod, expr.slice, env)
        try:
            return base[key] if base is not UNKNOWN and key is not UNKNOWN else UNKNOWN
        except (KeyError, IndexError, TypeError):
            return UNKNOWN
    return UNKNOWN


def entries(mod, expr):
    """[(key, default)] of a table expression: a dict (its items), a tuple or list of names
    (NODEFAULT), their sums, ``tuple(X)`` / ``list(X)`` / ``X.keys()`` / ``X.items()`` /
    ``zip(A, B)`` (pairs of A's and B's keys), a string (its characters); None when unknown."""
    if isinstance(expr, ast.Call):
        f = expr.func
        if isinstance(f, ast.Name) and f.id in ('tuple', 'list', 'set', 'sorted', 'frozenset') and len(expr.args) == 1:
            return entries(mod, expr.args[0])
        if isinstance(f, ast.Name) and f.id == 'zip' and len(expr.args) == 2:
            a, b = entries(mod, expr.args[0]), entries(mod, expr.args[1])
            return None if a is None or b is None else [(x[0], y[0]) for x, y in zip(a, b)]
        if isinstance(f, ast.Attribute) and f.attr in ('items', 'keys') and not expr.args:
            return entries(mod, f.value)
        if isinstance(f, ast.Name) and f.id == 'dict' and not expr.args:
            return [(k.arg, evaluate(mod, k.value)) for k in expr.keywords if k.arg]
        return None
    if isinstance(expr, ast.BinOp) and isinstance(expr.op, ast.Add):
        a, b = entries(mod, expr.left), entries(mod, expr.right)
        return None if a is None or b is None else a + b
    if isinstance(expr, ast.Dict):
        out = []
        for k, v in zip(expr.keys, expr.values):
            if k is None:
                inner = entries(mod, v)
                if inner is None:
                    return None
                out += inner
            else:
                out.append((evaluate(mod, k), evaluate(mod, v)))
        return out
    if isinstance(expr, (ast.Tuple, ast.List, ast.Set)):
        return [(evaluate(mod, e), NODEFAULT) for e in expr.elts]
    if isinstance(expr, ast.Constant) and isinstance(expr.value, str):
        return [(c, NODEFAULT) for c in expr.value]
    if isinstance(expr, (ast.Name, ast.Attribute)):
        what = resolve(mod, expr)
        if what and what[0] == 'value':
            return entries(what[1], what[2])
    return None


# --- scanning a node ----------------------------------------------------------------------------

class Surface:
    """What one node reads and offers."""

    def __init__(self, executable, module):
        self.executable, self.module = executable, module
        self.params = {}        # name (without '~') -> set of defaults (NODEFAULT, UNKNOWN or a value)
        self.topics = set()     # (kind, name)
        self.unresolved = []    # (file:line, what) the scan could not name

    def param(self, name, default):
        self.params.setdefault(name, set()).add(_hashable(default))

    def literal_default(self, name):
        """The one literal default the code gives ``name`` (several reads must agree), else
        UNKNOWN; NODEFAULT when it is read without one only."""
        ds = self.params.get(name, set())
        known = {d for d in ds if d is not UNKNOWN and d is not NODEFAULT}
        if len(known) == 1 and UNKNOWN not in ds:
            return _unhashable(next(iter(known)))
        if not known and ds == {NODEFAULT}:
            return NODEFAULT
        return UNKNOWN


def _hashable(v):
    if isinstance(v, list):
        return ('__list__',) + tuple(_hashable(x) for x in v)
    if isinstance(v, dict):
        return ('__dict__',) + tuple(sorted((k, _hashable(x)) for k, x in v.items()))
    return v


def _unhashable(v):
    if isinstance(v, tuple) and v and v[0] == '__list__':
        return [_unhashable(x) for x in v[1:]]
    if isinstance(v, tuple) and v and v[0] == '__dict__':
        return {k: _unhashable(x) for k, x in v[1:]}
    return v


class Scanner:
    def __init__(self, root=ROOT):
        self.root = root
        self.registry = Registry(root)

    def scan(self, executable, script):
        dotted = entry_module(script)
        mod = self.registry.module(dotted) if dotted else self.registry.script(script)
        if mod is None:
            raise LookupError('%s: its module %s is not under src/**/src/' % (executable, dotted))
        surface = Surface(executable, mod.name)
        self.own = mod
        # the functions to scan: the node's whole module, then whatever of the workspace it uses
        todo = [(mod, mod.tree)]
        seen = set()
        self.calls = []          # (module, ast.Call) of every scanned call, for getters and tables
        scanned = []
        while todo:
            m, node = todo.pop()
            if (m.path, id(node)) in seen:
                continue
            seen.add((m.path, id(node)))
            scanned.append((m, node))
            for sub in ast.walk(node):
                if isinstance(sub, ast.Call):
                    self.calls.append((m, sub))
                if isinstance(sub, (ast.Name, ast.Attribute)) and isinstance(getattr(sub, 'ctx', None), ast.Load):
                    what = resolve(m, sub)
                    if what and what[0] == 'def' and what[1] is not m:
                        todo.append((what[1], what[2]))
                    elif what and what[0] == 'def' and what[1] is m and m is not mod:
                        todo.append((m, what[2]))
        for m, node in scanned:
            for sub in ast.walk(node):
                if isinstance(sub, ast.Call):
                    self._call(surface, m, sub)
        return surface

    # names -------------------------------------------------------------------------------
    def _bindings(self, mod, node, name):
        """Values a local ``name`` takes where ``node`` uses it: [(value, default)] from an
        enclosing loop or comprehension over a table, ('param', lambda/function, index) for an
        argument of the enclosing lambda or function, or None."""
        cur = node
        while cur in mod.parent:
            parent = mod.parent[cur]
            gens = []
            if isinstance(parent, (ast.For, ast.comprehension)):
                gens = [parent]
            elif isinstance(parent, (ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp)):
                gens = parent.generators
            for g in gens:
                found = self._from_target(mod, g.target, g.iter, name)
                if found is not None:
                    return found
            if isinstance(parent, (ast.Lambda, ast.FunctionDef)):
                names = [a.arg for a in parent.args.args]
                if name in names:
                    return ('param', parent, names.index(name))
                if isinstance(parent, ast.FunctionDef) and mod is self.own:
                    local = [n.value for n in ast.walk(parent) if isinstance(n, ast.Assign)
                             and any(isinstance(t, ast.Name) and t.id == name for t in n.targets)]
                    if len(local) == 1:
                        return ('local', local[0])
            cur = parent
        return None

    def _from_target(self, mod, target, it, name):
        rows = entries(mod, it)
        if isinstance(target, ast.Name) and target.id == name:
            return rows and [(k, d) for k, d in rows]
        if isinstance(target, ast.Tuple) and len(target.elts) == 2 and all(isinstance(e, ast.Name) for e in target.elts):
            if rows is None:
                return None
            k, v = target.elts[0].id, target.elts[1].id
            if name == k:
                return [(key, d) for key, d in rows]
            if name == v:
                return [(d, NODEFAULT) for _, d in rows]
        return None

    def strings(self, mod, expr, loop=None):
        """Every string ``expr`` can be, as [(string, default-or-None)], parts a caller gives
        replaced by PLACEHOLDER; None when the name itself is unknown."""
        v = evaluate(mod, expr)
        if isinstance(v, str):
            return [(v, None)]
        if isinstance(expr, ast.Name):
            b = self._bindings(mod, expr, expr.id)
            if isinstance(b, list):
                return [(k, d) for k, d in b if isinstance(k, str)]
            if isinstance(b, tuple) and b[0] == 'param':
                fn, idx = b[1], b[2]
                if mod is self.own and isinstance(fn, ast.FunctionDef):
                    defaults = fn.args.defaults
                    k = idx - (len(fn.args.args) - len(defaults))
                    if k >= 0 and isinstance(evaluate(mod, defaults[k]), str):
                        return [(evaluate(mod, defaults[k]), None)]
                return None
            if isinstance(b, tuple) and b[0] == 'local':
                return self.strings(mod, b[1])
            return None
        if isinstance(expr, ast.Subscript):
            key = evaluate(mod, expr.slice)
            if isinstance(expr.value, ast.Name) and isinstance(key, str):
                b = self._bindings(mod, expr.value, expr.value.id)
                if isinstance(b, tuple) and b[0] == 'local':
                    table = evaluate(mod, b[1])
                    if isinstance(table, dict) and isinstance(table.get(key), str):
                        return [(table[key], None)]
            return None
        if isinstance(expr, ast.BinOp) and isinstance(expr.op, (ast.Add, ast.Mod)):
            left = self.strings(mod, expr.left)
            if isinstance(expr.op, ast.Add):
                right = self.strings(mod, expr.right)
                left = left if left is not None else [(PLACEHOLDER, None)]
                right = right if right is not None else [(PLACEHOLDER, None)]
                return [(a + b, da if da is not None else db) for a, da in left for b, db in right]
            if left is None:
                return None
            args = expr.right.elts if isinstance(expr.right, ast.Tuple) else [expr.right]
            options = []
            for a in args:
                s = self.strings(mod, a)
                options.append(s if s is not None else [(PLACEHOLDER, None)])
            out = []
            for fmt, d in left:
                combos = [[]]
                for opt in options:
                    combos = [c + [o] for c in combos for o in opt]
                for c in combos:
                    try:
                        out.append((fmt % tuple(x for x, _ in c), d if d is not None else c[0][1]))
                    except (TypeError, ValueError):
                        pass
            return out
        if isinstance(expr, ast.JoinedStr):
            out = [('', None)]
            for part in expr.values:
                if isinstance(part, ast.Constant):
                    out = [(s + part.value, d) for s, d in out]
                else:
                    s = self.strings(mod, part.value) or [(PLACEHOLDER, None)]
                    out = [(a + b, da or db) for a, da in out for b, db in s]
            return out
        return None

    # calls -------------------------------------------------------------------------------
    def _call(self, surface, mod, call):
        f = call.func
        attr = f.attr if isinstance(f, ast.Attribute) else None
        owner = _dotted(f.value) if isinstance(f, ast.Attribute) else None
        if owner == 'rospy' and attr in PARAM_CALLS and call.args:
            self._param_call(surface, mod, call)
        elif owner == 'rospy' and attr in KINDS and call.args:
            names = self.strings(mod, call.args[0])
            if names is None:
                surface.unresolved.append(('%s:%d' % (mod.path, call.lineno), 'rospy.%s' % attr))
            for name, _ in names or ():
                surface.topics.add((KINDS[attr], name))
        elif attr == 'TransformBroadcaster' and owner == 'tf2_ros':
            surface.topics.add(('pub', '/tf'))

    def _param_call(self, surface, mod, call):
        name_expr = call.args[0]
        default_expr = call.args[1] if len(call.args) > 1 else None
        if isinstance(name_expr, ast.Constant) and name_expr.value == '~':
            return self._whole_namespace(surface, mod, call)
        if self._getter(surface, mod, call):
            return
        names = self.strings(mod, name_expr)
        if names is None or any(PLACEHOLDER in name for name, _ in names):
            surface.unresolved.append(('%s:%d' % (mod.path, call.lineno), 'rospy.' + call.func.attr))
            return
        for name, loop_default in names:
            if name.startswith('~'):
                surface.param(name[1:], self._default(mod, default_expr, loop_default))

    def _default(self, mod, expr, loop_default):
        if expr is None:
            return NODEFAULT
        if isinstance(expr, ast.Name) and loop_default is not None:
            b = self._bindings(mod, expr, expr.id)
            if isinstance(b, list):
                return loop_default
        v = evaluate(mod, expr)
        return UNKNOWN if v is UNKNOWN else v

    def _getter(self, surface, mod, call):
        """rospy.get_param(PREFIX + name, default) inside ``lambda name, default: ...``: the
        names are those the helper the lambda is given asks it for. False when the call is not
        of that form."""
        expr = call.args[0]
        if not (isinstance(expr, ast.BinOp) and isinstance(expr.op, ast.Add) and isinstance(expr.left, ast.Constant)
                and isinstance(expr.right, ast.Name)):
            return False
        prefix = expr.left.value
        b = self._bindings(mod, expr.right, expr.right.id)
        if not (isinstance(b, tuple) and b[0] == 'param' and isinstance(b[1], ast.Lambda)):
            return False
        lam = b[1]
        host = mod.parent.get(lam)
        what = resolve(mod, host.func) if isinstance(host, ast.Call) else None
        if not (what and what[0] == 'def' and isinstance(what[2], ast.FunctionDef)):
            surface.unresolved.append(('%s:%d' % (mod.path, call.lineno), 'a getter given to an unknown helper'))
            return True
        self._getter_calls(surface, what[1], what[2], host, lam, prefix, set())
        return True

    def _getter_calls(self, surface, hmod, fn, host, arg, prefix, seen):
        """The names helper ``fn`` (called by ``host`` with the getter ``arg``) asks its getter
        for, and those of every helper it hands the getter on to (``filter_params(get)``)."""
        if fn in seen:
            return
        seen.add(fn)
        pos = [i for i, a in enumerate(host.args) if a is arg]
        kw = [k.arg for k in host.keywords if k.value is arg]
        argnames = [a.arg for a in fn.args.args]
        getter = argnames[pos[0]] if pos else (kw[0] if kw else None)
        for sub in ast.walk(fn):
            if not isinstance(sub, ast.Call):
                continue
            if isinstance(sub.func, ast.Name) and sub.func.id == getter and sub.args:
                for name, loop_default in self.strings(hmod, sub.args[0]) or ():
                    full = prefix + name
                    if full.startswith('~'):
                        d = self._default(hmod, sub.args[1] if len(sub.args) > 1 else None, loop_default)
                        surface.param(full[1:], d)
                continue
            passed = [a for a in list(sub.args) + [k.value for k in sub.keywords]
                      if isinstance(a, ast.Name) and a.id == getter]
            if passed:
                what = resolve(hmod, sub.func)
                if what and what[0] == 'def' and isinstance(what[2], ast.FunctionDef):
                    self._getter_calls(surface, what[1], what[2], sub, passed[0], prefix, seen)
                else:
                    surface.unresolved.append(('%s:%d' % (hmod.path, sub.lineno), 'a getter given to an unknown helper'))

    def _whole_namespace(self, surface, mod, call):
        """params = rospy.get_param('~') in a function that checks them against a table it is
        given (``set(params) - set(known)``): the names are the callers' tables."""
        fn = call
        while fn in mod.parent and not isinstance(fn, ast.FunctionDef):
            fn = mod.parent[fn]
        if not isinstance(fn, ast.FunctionDef):
            return
        argnames = [a.arg for a in fn.args.args]
        tables = [sub.args[0].id for sub in ast.walk(fn)
                  if isinstance(sub, ast.Call) and isinstance(sub.func, ast.Name) and sub.func.id == 'set'
                  and sub.args and isinstance(sub.args[0], ast.Name) and sub.args[0].id in argnames]
        for table in tables:
            idx = argnames.index(table)
            for cmod, c in self.calls:
                what = resolve(cmod, c.func)
                if not (what and what[0] == 'def' and what[2] is fn):
                    continue
                arg = c.args[idx] if idx < len(c.args) else next(
                    (k.value for k in c.keywords if k.arg == table), None)
                for key, default in entries(cmod, arg) or ():
                    if isinstance(key, str):
                        surface.param(key, default)


def scan_all(root=ROOT):
    """{executable: Surface} of every node of the workspace."""
    scanner = Scanner(root)
    return {exe: scanner.scan(exe, path) for exe, path in executables(root).items()}


def show(value):
    if value is NODEFAULT:
        return 'required/none'
    if value is UNKNOWN:
        return '(computed)'
    return repr(value)


def main(argv):
    surfaces = scan_all()
    for exe in argv or sorted(surfaces):
        s = surfaces[exe]
        print('== %s (%s)' % (exe, s.module))
        for name in sorted(s.params):
            print('   param ~%s  default %s' % (name, show(s.literal_default(name))))
        for kind, name in sorted(s.topics):
            print('   %s %s' % (kind, name))
        for where, what in s.unresolved:
            print('   (name not known statically: %s at %s)' % (what, os.path.relpath(where, ROOT)))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
