#!/usr/bin/env python3
"""The layering rules of strnav's libraries, checked on a build tree.

Usage: check_layering.py BUILD_DIR

1. BUILD_DIR/link_interfaces.txt (written by CMake: each module's link libraries, public
   and private) against ALLOWED: a module links only the strnav modules it may use,
   and the heavy third-party libraries only where they belong (ROS1's rosbag in sim
   and datasets, PCL in datasets).
2. What the dynamic linker loads for each built libstrnav_*.so (ldd: the whole closure)
   against the same rules: no module's closure holds a strnav library it may not use,
   librosbag or libpcl where they do not belong.
Prints each violation and exits 1; exits 0 when all rules hold.
"""
import os
import re
import subprocess
import sys

# The strnav modules each module may link (directly or through others).
ALLOWED = {
    'common': set(),
    'optimization': set(),
    'model': {'common'},
    'control': {'model', 'optimization', 'common'},
    'planning': {'model', 'optimization', 'common'},
    'sim': {'model', 'planning', 'optimization', 'common'},
    'tuning': {'control', 'model', 'optimization', 'common'},
    'estimation': {'planning', 'model', 'optimization', 'common'},
    'datasets': {'estimation', 'planning', 'model', 'optimization', 'common'},
    'navigation': {'control', 'planning', 'estimation', 'model', 'optimization', 'common'},
}
# Heavy third-party libraries: (pattern in CMake names, pattern in ldd names) -> modules.
HEAVY = {
    'rosbag': (r'strnav_rosbag|rosbag', r'librosbag|libroscpp', {'sim', 'datasets'}),
    'pcl': (r'pcl_', r'libpcl_', {'datasets'}),
}


def main():
    build = sys.argv[1]
    problems = []
    listing = os.path.join(build, 'link_interfaces.txt')
    modules = {}
    for line in open(listing):
        name, _, deps = line.strip().partition(':')
        deps = re.sub(r'\$<BUILD_INTERFACE:([^>]*)>', r'\1', deps).split()
        modules[name] = deps
    for name, deps in modules.items():
        if name not in ALLOWED:
            problems.append(f'{name}: a module without a layering rule (add it to ALLOWED)')
            continue
        for d in deps:
            m = re.fullmatch(r'strnav::(\w+)', d)
            if m and m.group(1) not in ALLOWED[name]:
                problems.append(f'{name} links strnav::{m.group(1)} (allowed: '
                                f'{", ".join(sorted(ALLOWED[name])) or "no strnav module"})')
            for heavy, (cmake_re, _, where) in HEAVY.items():
                if re.search(cmake_re, d) and name not in where:
                    problems.append(f'{name} links {d} ({heavy} belongs in {", ".join(sorted(where))})')
    missing = set(ALLOWED) - set(modules)
    for name in sorted(modules):
        so = None
        for root, _, files in os.walk(build):
            if f'libstrnav_{name}.so' in files:
                so = os.path.join(root, f'libstrnav_{name}.so')
                break
        if so is None:
            problems.append(f'{name}: libstrnav_{name}.so not found under {build}')
            continue
        loaded = subprocess.run(['ldd', so], capture_output=True, text=True, check=True).stdout
        for lib in re.findall(r'libstrnav_(\w+)\.so', loaded):
            if lib != name and lib not in ALLOWED.get(name, set()):
                problems.append(f'{name}: ldd {so} loads libstrnav_{lib}.so')
        for heavy, (_, ldd_re, where) in HEAVY.items():
            if re.search(ldd_re, loaded) and name not in where:
                problems.append(f'{name}: ldd {so} loads {heavy}')
    for p in problems:
        print('layering:', p)
    print(f'{len(modules)} modules checked; {len(problems)} violation(s)'
          + (f'; no module yet: {", ".join(sorted(missing))}' if missing else ''))
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
