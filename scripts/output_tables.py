"""Rewrite the output tables of docs/*.md from the compiled core's table of outputs.

Each table between '<!-- outputs:WHICH -->' and '<!-- /outputs -->' (WHICH: fields, topics,
columns, diagnostics) is made by `uwarm_manip.model.outputs.docs_table`; test/test_docs_tables.py
fails while a page differs. Run after adding an output: python scripts/output_tables.py
"""
import glob
import os

from uwarm_manip.model.outputs import render_docs

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    for path in sorted(glob.glob(os.path.join(ROOT, 'docs', '*.md'))):
        with open(path, encoding='utf-8') as handle:
            text = handle.read()
        rendered = render_docs(text)
        if rendered != text:
            with open(path, 'w', encoding='utf-8') as handle:
                handle.write(rendered)
            print(f'rewrote {os.path.relpath(path, ROOT)}')


if __name__ == '__main__':
    main()
