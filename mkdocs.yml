site_name: poise
site_description: Real-time balance and walking control for humanoid robots with a parallel ankle
docs_dir: docs
# docs/reference/*.md are generated first (python docs/gen_reference.py); the scripts are not pages
exclude_docs: |
  *.py
strict: true
validation:
  nav:
    omitted_files: info
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

theme:
  name: material
  font: false        # no web fonts fetched: the site builds and reads offline
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.highlight

extra_css:
  - stylesheets/extra.css

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts:
      - The 1 kHz tick: concepts/tick.md
      - The parallel ankle: concepts/parallel-ankle.md
      - State estimation: concepts/estimator.md
      - Whole-body control: concepts/wbc.md
      - Momentum coordination and push recovery: concepts/momentum.md
      - Foot tilting and the push-recovery strategies: concepts/foot-tilting.md
      - Walking: concepts/walking.md
      - Walking commands and their limits: concepts/walking_commands.md
      - Torque and position drives: concepts/drives.md
      - Global Motion Control: concepts/gmc.md
      - Buses, poise_rt and the virtual robot: concepts/realtime.md
      - The papers poise implements: concepts/papers.md
  - How-to:
      - Tune the controller: howto/tune.md
      - Run poise_rt: howto/run-poise-rt.md
      - Read a log: howto/read-a-log.md
      - View a run: howto/view-a-run.md
      - Measure (benchmarks): howto/benchmark.md
      - Run a sweep: howto/sweep.md
      - Bring your own robot: howto/own-robot.md
  - Reference (generated):
      - Command line: reference/cli.md
      - Configuration: reference/config.md
      - Log columns: reference/log.md
      - Robot files: reference/robot.md
      - Sweep specifications: reference/sweep.md
  - Results (generated): results.md
