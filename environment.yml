# conda / mamba environment for the workbook (conda-forge). (JupyterHub and BinderHub
# images are built by repo2docker from binder/ instead; see the README.)
#   conda env create -f environment.yml && conda activate infogr-primitives-projections
#   pip install --no-deps -e .
# The same packages and ranges as pyproject.toml (runtime and test extra);
# tests/test_packaging.py fails when the two disagree.
name: infogr-primitives-projections
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - pip
  # runtime
  - numpy>=2.1,<2.6
  - sympy>=1.14,<1.15
  - pyvista>=0.49,<0.50
  - vtk>=9.4,<9.8
  - jupyterlab>=4.4,<5
  - matplotlib>=3.9,<3.12
  - ipywidgets>=8.1,<9
  - nbformat>=5.10,<6
  - nbclient>=0.10,<0.12
  - nbconvert>=7.16,<8
  # test
  - pytest>=8.3,<10
  - nbval>=0.11,<0.12
  - hypothesis>=6.100,<7
  - mpmath>=1.3,<2
  - pytest-xdist>=3.6,<4
  - import-linter>=2.1,<3
  # from PyPI: not all of these are packaged for conda-forge
  - pip:
      - trame-pyvista[jupyter]>=0.3.6,<0.4
      - jupyterlab-rise>=0.43,<0.44
      - playwright>=1.66,<2
      - axe-playwright-python>=0.1.8,<0.2
      # grading extra (lecturers)
      - otter-grader>=7.0,<7.1
