# The documentation site: `bash docs/build.sh` (CI), `mkdocs serve` to browse it while writing.
site_name: sb3-olpomdp
site_description: OLPOMDP (Baxter & Bartlett's online direct policy search) for Stable-Baselines3, the URIS AUV task, and a comparison harness
docs_dir: docs
site_dir: build/site   # build/ is git-ignored
strict: true
# repo_url: https://github.com/OWNER/sb3-olpomdp   # with it, links to files of the repository go to GitHub
# extra:
#   repo_branch: main

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - toc.follow
  palette:
    - scheme: default
      toggle: {icon: material/brightness-7, name: dark mode}
    - scheme: slate
      toggle: {icon: material/brightness-4, name: light mode}

hooks:
  - docs/hooks.py

# Included into other pages by docs/hooks.py, or not pages at all
exclude_docs: |
  /dropin.md
  /benchmarks_sb3_path.md
  /report_scaling.md
  *.py
  *.sh

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true

plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [., envs]
          options:
            docstring_style: sphinx
            docstring_section_style: table
            extensions:
              - docs/griffe_sphinx_text.py:SphinxTextToMarkdown
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: false
            members_order: source
            merge_init_into_class: true
            filters: ["!^_"]
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - OLPOMDP: olpomdp.md
  - Environments:
      - URIS target following: envs/uris.md
      - Aliased tasks: envs/aliased.md
  - Harness:
      - Command line: harness/cli.md
      - Comparison specs: harness/spec.md
      - What the harness promises: harness/promises.md
      - What is trusted: trust.md
  - Results: results.md
  - Benchmarks: benchmarks.md
  - API reference:
      - OLPOMDP: api/olpomdp.md
      - Policies: api/policies.md
      - OLPOMDPOptions: api/options.md
      - Step rules: api/step_rules.md
      - Vector env adapter: api/vec_env.md
      - uris_auv: api/uris_auv.md
      - Fused engine: api/fused.md
  - Changelog: changelog.md
