site_name: pendviz
site_description: Equations of motion, multiple scales, exact periodic orbits, recordings, live streams and a 3D viewer for pendulum-like machines
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            merge_init_into_class: true
            show_signature_annotations: true
nav:
  - Home: index.md
  - Your machine in ten minutes: your_machine.md
  - The command line: cli.md
  - Analyses: analyses.md
  - Multiple scales: asymptotics.md
  - Steady states: steady_states.md
  - Conventions: conventions.md
  - Performance: performance.md
  - Gallery: gallery.md
  - Architecture: architecture.md
  - API reference: api.md
  - The papers:
      - papers/README.md
      - Errata: papers/errata.md
      - papers/seed-000.md
      - papers/seed-001.md
      - papers/seed-002.md
      - papers/seed-003.md
      - papers/seed-004.md
  - Models:
      - models/trbp.md
      - models/triple-pendulum.md
      - models/series-springs.md
      - models/spring-pendulum.md
      - models/rotating-spring-pendulum.md
      - models/duffing.md
      - models/elastic-pendulum.md
markdown_extensions:
  - tables
  - admonition
  - pymdownx.superfences
