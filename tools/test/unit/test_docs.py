"""The documentation against the code: the README stays a start page, every relative link
resolves, the benchmark page is what bench/results.json gives, and doc/nodes.md lists what
each node's code reads and names (tools/node_surface.py) and what each launch file declares.

Nodes are found by executable name (a file in a nodes/ folder under src/) and launch files by
file name, wherever their package is, so the checks hold while executables move between
packages."""
import glob
import math
import os
import re
import sys
import xml.etree.ElementTree as ET

import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(ROOT, 'tools'))
import bench_doc  # noqa: E402
import node_surface  # noqa: E402

README = os.path.join(ROOT, 'README.md')
NODES = os.path.join(ROOT, 'doc', 'nodes.md')
MAX_README_LINES = 250


def read(path):
    with open(path) as f:
        return f.read()


def doc_files():
    return [README, os.path.join(ROOT, 'ARCHITECTURE.md')] + sorted(glob.glob(os.path.join(ROOT, 'doc', '*.md')))


# --- markdown ------------------------------------------------------------------------------------

LINK = re.compile(r'!?\[[^\]]*\]\(([^)\s]+)(?:\s+"[^"]*")?\)')


def links(text):
    """Targets of the Markdown links and images of ``text``, outside code blocks and spans."""
    text = re.sub(r'```.*?```', '', text, flags=re.S)
    text = re.sub(r'`[^`\n]*`', '', text)
    return LINK.findall(text)


def slug(heading):
    """GitHub's anchor of a heading."""
    s = heading.strip().lower().replace('`', '')
    s = re.sub(r'[^\w\- ]', '', s)
    return s.replace(' ', '-')


def anchors(path):
    return {slug(m) for m in re.findall(r'^#+\s+(.*)$', read(path), re.M)}


def split_row(line):
    """The cells of a Markdown table row (pipes escaped or inside code spans do not split)."""
    cells, cur, code, k = [], '', False, 0
    line = line.strip()
    if line.startswith('|'):
        line = line[1:]
    while k < len(line):
        c = line[k]
        if c == '\\' and k + 1 < len(line):
            cur += line[k:k + 2]
            k += 2
            continue
        if c == '`':
            code = not code
        if c == '|' and not code:
            cells.append(cur.strip())
            cur = ''
        else:
            cur += c
        k += 1
    if cur.strip():
        cells.append(cur.strip())
    return cells


def tables(text):
    """[(header cells, [row cells])] of every table in ``text``."""
    out, block = [], []
    for line in text.splitlines() + ['']:
        if line.lstrip().startswith('|'):
            block.append(line)
            continue
        if len(block) >= 2:
            out.append((split_row(block[0]), [split_row(r) for r in block[2:]]))
        block = []
    return out


def code_spans(cell):
    return re.findall(r'`([^`]*)`', cell)


def sections(text, level):
    """{heading: body} of the headings of exactly ``level`` '#' (a body ends at the next heading
    of that level or above)."""
    out, head, body = {}, None, []
    for line in text.splitlines():
        m = re.match(r'^(#+)\s+(.*)$', line)
        if m and len(m.group(1)) <= level:
            if head is not None:
                out[head] = '\n'.join(body)
            head, body = (m.group(2) if len(m.group(1)) == level else None), []
        else:
            body.append(line)
    if head is not None:
        out[head] = '\n'.join(body)
    return out


def node_sections(text=None):
    """{executable: section text} of doc/nodes.md: the '## `exe` ...' sections."""
    out = {}
    for head, body in sections(text if text is not None else read(NODES), 2).items():
        names = code_spans(head)
        if names:
            out[names[0]] = body
    return out


def table_with(body, first):
    """The rows of the first table of ``body`` whose header starts with ``first``."""
    for header, rows in tables(body):
        if header and header[0].lower() == first:
            return header, rows
    return None, []


def documented_params(body):
    """{name without '~': (type, default cell)} of a section's param table."""
    header, rows = table_with(body, 'param')
    out = {}
    for row in rows:
        for name in code_spans(row[0]):
            if name.startswith('~'):
                out[name[1:]] = (row[1] if len(row) > 1 else '', row[2] if len(row) > 2 else '')
    return out


def documented_topics(body):
    """{(kind, name)} of a section's kind/name table, placeholders written as <>."""
    header, rows = table_with(body, 'kind')
    return {(row[0], normal(name)) for row in rows if len(row) > 1 for name in code_spans(row[1])}


def normal(name):
    return re.sub(r'<[^>]*>', '<>', name).lstrip('/')


def topic_documented(kind, name, documented):
    """A name the code writes matches the doc's name for it: the same, or the doc's ends with it
    (the code gives a relative name that the doc shows resolved, /<agent>/robot_pose, or a
    computed prefix and a name, <>closest, that the doc shows as /<agent>/safety_filter/closest)."""
    name = normal(name)
    for k, d in documented:
        if k != kind:
            continue
        if d == name or d.endswith('/' + name) or (name.startswith('<>/') and d.endswith(name[2:])) \
                or (name.startswith('<>') and d.endswith('/' + name[2:])):
            return True
    return False


def doc_default(cell):
    """The default a doc cell gives: its first code span as YAML (`0.25`, `world`, `true`);
    'required'; or None when it gives none in code."""
    if cell.strip().lower().startswith('required'):
        return 'required'
    spans = code_spans(cell)
    if not spans:
        return None
    try:
        return ('value', yaml.safe_load(spans[0]))
    except yaml.YAMLError:
        return ('value', spans[0])


def same_value(a, b):
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(a, b, rel_tol=0, abs_tol=1e-12)
    return a == b


# --- 1. the README is a start page, every link resolves --------------------------------------------

def test_readme_is_short():
    n = len(read(README).splitlines())
    assert n <= MAX_README_LINES, 'README.md has %d lines, at most %d: move the rest to doc/' % (n, MAX_README_LINES)


@pytest.mark.parametrize('path', doc_files(), ids=lambda p: os.path.relpath(p, ROOT))
def test_relative_links_resolve(path):
    bad = []
    for target in links(read(path)):
        if re.match(r'^[a-z]+:', target):
            continue                                    # http:, https:, mailto:
        file_part, _, anchor = target.partition('#')
        dest = os.path.normpath(os.path.join(os.path.dirname(path), file_part)) if file_part else path
        if not os.path.exists(dest):
            bad.append('%s (no such file)' % target)
        elif anchor and dest.endswith('.md') and anchor not in anchors(dest):
            bad.append('%s (no such heading)' % target)
    assert not bad, '%s: broken links: %s' % (os.path.relpath(path, ROOT), ', '.join(bad))


def test_the_link_check_sees_a_broken_link():
    assert links('see [x](doc/none.md) and ![p](a.png) but not `[y](z.md)`') == ['doc/none.md', 'a.png']


# --- 2. generated figures ---------------------------------------------------------------------------

def test_benchmarks_page_is_generated_from_results_json():
    data = bench_doc.load()
    assert read(bench_doc.DOC) == bench_doc.benchmarks_md(data), \
        'doc/benchmarks.md is not what tools/bench_doc.py makes from bench/results.json: run it'


def test_readme_figures_are_generated_from_results_json():
    text = read(README)
    assert text.count(bench_doc.BEGIN) == 1 and text.count(bench_doc.END) == 1
    assert text == bench_doc.with_readme_block(text, bench_doc.load()), \
        "the README's generated block is out of date: run tools/bench_doc.py"


def test_benchmarks_page_says_when_where_and_how():
    data = bench_doc.load()
    page = bench_doc.benchmarks_md(data)
    meta = data['meta']
    for fact in (meta['date'][:10], '%d cores' % meta['cores'], 'load average %.1f' % meta['load_before'],
                 '`make bench`', meta['host'], 'Generated by `tools/bench_doc.py`'):
        assert fact in page


def test_hand_run_figures_are_dated():
    """The benchmarks make bench does not run keep their figures in files that say when."""
    ra = bench_doc.run_all()
    for script in ra.BY_HAND:
        assert script in bench_doc.BY_HAND_FIGURES, '%s has no figures file in tools/bench_doc.py' % script
        link = bench_doc.BY_HAND_FIGURES[script][0]
        path, _, anchor = link.partition('#')
        text = read(os.path.join(ROOT, 'doc', path))
        assert re.search(r'20\d\d-\d\d-\d\d', text), '%s has no date' % path


# --- 3. the node reference against the code ---------------------------------------------------------

SURFACES = node_surface.scan_all()


def test_every_node_has_a_section():
    missing = sorted(set(SURFACES) - set(node_sections()))
    assert not missing, 'doc/nodes.md has no section for %s' % missing
    stale = sorted(set(node_sections()) - set(SURFACES) - {n for n in node_sections() if n.endswith('.launch')})
    assert not stale, 'doc/nodes.md documents executables that are not under src/*/nodes/: %s' % stale


def test_the_scan_finds_the_nodes():
    """A scan that finds nothing would make the checks below pass by construction."""
    assert {'formation_stabilization_node', 'safety_filter', 'pose_conv_node', 'first_turn_then_move_node',
            'turtlesim_node', 'spawn_agents', 'scenario', 'lossy_relay', 'robot_nodes'} <= set(SURFACES)
    assert {'h', 'adjacency', 'workspace'} <= set(SURFACES['formation_stabilization_node'].params)   # a table
    assert {'gamma', 'input_wait'} <= set(SURFACES['safety_filter'].params)                          # dicts
    assert {'max_linear', 'rate'} <= set(SURFACES['first_turn_then_move_node'].params)               # a getter
    assert {'background_r', 'pace'} <= set(SURFACES['turtlesim_node'].params)
    assert ('srv', '~set_formation') in SURFACES['formation_stabilization_node'].topics


@pytest.mark.parametrize('exe', sorted(SURFACES))
def test_parameters_match_the_code(exe):
    surface = SURFACES[exe]
    doc = documented_params(node_sections().get(exe, ''))
    code = set(surface.params)
    assert set(doc) == code, ('doc/nodes.md, %s: parameters the code reads but the doc lacks: %s; documented '
                              'but not read: %s' % (exe, sorted(code - set(doc)), sorted(set(doc) - code)))


@pytest.mark.parametrize('exe', sorted(SURFACES))
def test_defaults_match_the_code(exe):
    surface = SURFACES[exe]
    doc = documented_params(node_sections().get(exe, ''))
    bad = []
    for name, (_, cell) in sorted(doc.items()):
        code = surface.literal_default(name)
        given = doc_default(cell)
        if given == 'required':
            if code not in (node_surface.NODEFAULT, None):
                bad.append('~%s: documented as required, the code defaults it to %r' % (name, code))
            continue
        if code in (node_surface.UNKNOWN, node_surface.NODEFAULT) or code is None:
            continue                                   # computed, or none: the doc says in words
        if given is None or not same_value(given[1], code):
            bad.append('~%s: the code\'s default is %r, the doc says %r' % (name, code, cell))
    assert not bad, 'doc/nodes.md, %s: %s' % (exe, '; '.join(bad))


@pytest.mark.parametrize('exe', sorted(SURFACES))
def test_topics_and_services_are_documented(exe):
    documented = documented_topics(node_sections().get(exe, ''))
    missing = sorted('%s %s' % t for t in SURFACES[exe].topics if not topic_documented(t[0], t[1], documented))
    assert not missing, 'doc/nodes.md, %s: the code names %s, the doc does not' % (exe, missing)


# --- launch files ---------------------------------------------------------------------------------

def launch_files():
    """{file name: path} of every launch file of the workspace (src/ and launch/)."""
    paths = glob.glob(os.path.join(ROOT, 'src', '**', '*.launch'), recursive=True) + \
        glob.glob(os.path.join(ROOT, 'launch', '*.launch'))
    out = {}
    for p in sorted(paths):
        if '/test/' not in p and '/build/' not in p:
            out.setdefault(os.path.basename(p), p)
    return out


def declared(path):
    """{arg: default or None (required)} of a launch file's own args (not those with a value=)."""
    root = ET.parse(path).getroot()
    return {a.get('name'): a.get('default') for a in root.findall('arg') if a.get('value') is None}


def included(path, files):
    """The args declared by every launch file ``path`` includes, transitively."""
    out = {}
    for inc in ET.parse(path).getroot().iter('include'):
        name = os.path.basename(inc.get('file', ''))
        if name in files and files[name] != path:
            out.update(declared(files[name]))
            out.update(included(files[name], files))
    return out


def launch_sections():
    """{launch file name: (section text, how many files the section covers)} of doc/nodes.md."""
    out = {}
    for head, body in sections(read(NODES), 3).items():
        names = [n for n in code_spans(head) if n.endswith('.launch')]
        for n in names:
            out[n] = (body, len(names))
    return out


def launch_table(body):
    header, rows = table_with(body, 'arg')
    return {code_spans(r[0])[0]: r[1] for r in rows if code_spans(r[0])}


def test_every_launch_file_is_documented():
    files, docs = launch_files(), launch_sections()
    assert len(files) >= 10, files
    missing = sorted(set(files) - set(docs))
    assert not missing, 'doc/nodes.md has no section for %s' % missing


@pytest.mark.parametrize('name', sorted(launch_files()))
def test_launch_args_match_the_file(name):
    files = launch_files()
    body, shared = launch_sections().get(name, ('', 1))
    doc = launch_table(body)
    own = declared(files[name])
    needed = set(own) - set(included(files[name], files))     # a wrapper documents what it adds
    assert needed <= set(doc), 'doc/nodes.md, %s: args not documented: %s' % (name, sorted(needed - set(doc)))
    assert set(doc) <= set(own), 'doc/nodes.md, %s: documents args it does not declare: %s' % (
        name, sorted(set(doc) - set(own)))
    if shared > 1:
        return                                        # one table for several files: names only
    bad = []
    for arg, cell in doc.items():
        want = own[arg]
        if want is None:
            if not cell.lower().startswith('required'):
                bad.append('%s is required, the doc says %r' % (arg, cell))
            continue
        spans = code_spans(cell)
        got = '' if spans and spans[0] == '""' else (spans[0] if spans else None)
        if got != want:
            bad.append('%s defaults to %r, the doc says %r' % (arg, want, cell))
    assert not bad, 'doc/nodes.md, %s: %s' % (name, '; '.join(bad))


def test_readme_launch_args_match_formation_launch():
    """The README's table of the args users set most: each declared by formation.launch, with its
    default; and the public ones among them."""
    formation = declared(launch_files()['formation.launch'])
    header, rows = table_with(read(README), 'arg')
    readme = {code_spans(r[0])[0]: r[1] for r in rows if code_spans(r[0])}
    for arg in ('seed', 'config', 'real_time_factor', 'record', 'bag', 'sim', 'safety', 'safety_distance',
                'one_process', 'distributed', 'rviz'):
        assert arg in readme, 'the README\'s launch table lacks %s' % arg
    for arg, cell in readme.items():
        assert arg in formation, 'the README documents %s, which formation.launch does not declare' % arg
        assert code_spans(cell)[:1] == [formation[arg]], '%s: formation.launch says %r, the README %r' % (
            arg, formation[arg], cell)


# --- counted facts ----------------------------------------------------------------------------------

def test_bad_configuration_count():
    """robustness.md's number of bad configurations is bad_configs.py's."""
    found = glob.glob(os.path.join(ROOT, 'src', '**', 'test', 'bad_configs.py'), recursive=True)
    assert len(found) == 1, found
    sys.path.insert(0, os.path.dirname(found[0]))
    try:
        import bad_configs
    finally:
        sys.path.pop(0)
    said = re.findall(r'the (\d+) cases of `test/bad_configs.py`', read(os.path.join(ROOT, 'doc', 'robustness.md')))
    assert said == [str(len(bad_configs.CASES))], (said, len(bad_configs.CASES))
