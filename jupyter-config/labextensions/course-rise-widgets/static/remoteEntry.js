/* The workbook's JupyterLab loads this extension from jupyter-config/labextensions/
   (LabServerApp.extra_labextensions_path in ../../../jupyter_server_config.py).

   Why: RISE's slideshow (jupyterlab-rise 0.43, "Render as Reveal Slideshow") is a page of
   its own, built from JupyterLab 4.3 packages without @jupyterlab/console. The widget
   manager of ipywidgets 8 (@jupyter-widgets/jupyterlab-manager) asks the page for that
   package (only for the token IConsoleTracker, an optional dependency) and fails to load
   when it is missing: "Shared module @jupyterlab/console doesn't exist in shared scope
   default". Without the widget manager the slideshow shows each widget's fallback picture
   (image/png) instead of the live sliders (jupyterlab-contrib/rise issue 119).

   This file is a module-federation container with no code of its own: when a page
   initialises it and has no @jupyterlab/console, it adds one to the page's shared scope
   that holds just the IConsoleTracker token. Nothing provides that token in the
   slideshow, so the widget manager starts without a console tracker, as an optional
   dependency allows. In JupyterLab itself @jupyterlab/console exists and nothing changes.
   Plain JavaScript, no build step: it must work offline from a checkout. */
(function () {
  'use strict';
  var NAME = 'course-rise-widgets';
  var SHARED = '@jupyterlab/console';
  var VERSION = '4.0.0';

  function newestEntry(versions) {
    var newest = null;
    Object.keys(versions || {}).forEach(function (version) {
      var parts = version.split('.').map(Number);
      if (newest === null || compare(parts, newest.parts) > 0) {
        newest = { parts: parts, entry: versions[version] };
      }
    });
    return newest === null ? null : newest.entry;
  }

  function compare(a, b) {
    for (var i = 0; i < Math.max(a.length, b.length); i++) {
      var difference = (a[i] || 0) - (b[i] || 0);
      if (difference !== 0) return difference;
    }
    return 0;
  }

  function consoleModule(shareScope) {
    // A real Lumino Token when the page shares @lumino/coreutils (it always does), so the
    // plugin registry treats it like any other token.
    var coreutils = newestEntry(shareScope['@lumino/coreutils']);
    var made = coreutils
      ? Promise.resolve(coreutils.get()).then(function (factory) {
          coreutils.loaded = 1;
          var Token = factory().Token;
          return new Token('@jupyterlab/console:IConsoleTracker',
                           'A console tracker (none in the slideshow).');
        })
      : Promise.resolve({ name: '@jupyterlab/console:IConsoleTracker', description: '' });
    return made.then(function (token) {
      var exports = { IConsoleTracker: token };
      return function () { return exports; };
    });
  }

  var container = {
    init: function (shareScope) {
      if (!shareScope || Object.prototype.hasOwnProperty.call(shareScope, SHARED)) {
        return;
      }
      var versions = {};
      versions[VERSION] = {
        from: NAME,
        eager: false,
        get: function () { return consoleModule(shareScope); }
      };
      shareScope[SHARED] = versions;
    },
    get: function (module) {
      return Promise.reject(new Error(NAME + ' has no module ' + module));
    }
  };

  window._JUPYTERLAB = window._JUPYTERLAB || {};
  window._JUPYTERLAB[NAME] = container;
})();
