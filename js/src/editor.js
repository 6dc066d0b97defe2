// The script editor of mocaptutor's ScriptLab, rendered by anywidget.
//
// Synced traits (see mocaptutor/widgets/editor.py):
//   text           the script; typed text reaches Python after `debounce_ms` of quiet,
//                  text set from Python replaces the document without being echoed back
//   error_line     1-based line of the current error (0: none): a line decoration and a
//                  gutter class mark it
//   warning_lines  1-based lines with lint warnings (a fainter mark)
//   step_line      1-based line of the command the stepper stopped after (0: none)
//   debounce_ms    quiet time before a keystroke's text is sent
import { EditorState, RangeSet, StateEffect, StateField } from "@codemirror/state";
import {
  Decoration, EditorView, GutterMarker, drawSelection, gutterLineClass,
  highlightActiveLine, keymap, lineNumbers,
} from "@codemirror/view";
import { defaultKeymap, history, historyKeymap } from "@codemirror/commands";

const setMarks = StateEffect.define();

class LineClass extends GutterMarker {
  constructor(cls) { super(); this.elementClass = cls; }
  eq(other) { return other.elementClass === this.elementClass; }
}
const ERROR_GUTTER = new LineClass("mt-error-gutter");
const WARNING_GUTTER = new LineClass("mt-warning-gutter");
const ERROR_LINE = Decoration.line({ class: "mt-error-line" });
const WARNING_LINE = Decoration.line({ class: "mt-warning-line" });
const STEP_LINE = Decoration.line({ class: "mt-step-line" });

// {error: n, warnings: [n...], step: n} -> decorations and gutter markers for the document
function build(doc, marks) {
  const lines = [];
  for (const n of marks.warnings) if (n !== marks.error) lines.push([n, WARNING_LINE, WARNING_GUTTER]);
  if (marks.error > 0) lines.push([marks.error, ERROR_LINE, ERROR_GUTTER]);
  else if (marks.step > 0) lines.push([marks.step, STEP_LINE, null]);
  const valid = lines.filter(([n]) => n >= 1 && n <= doc.lines)
    .map(([n, d, g]) => [doc.line(n).from, d, g])
    .sort((a, b) => a[0] - b[0]);
  return {
    marks,
    deco: Decoration.set(valid.map(([pos, d]) => d.range(pos))),
    gutter: RangeSet.of(valid.filter(([, , g]) => g !== null).map(([pos, , g]) => g.range(pos))),
  };
}

const marksField = StateField.define({
  create: (state) => build(state.doc, { error: 0, warnings: [], step: 0 }),
  update(value, tr) {
    for (const e of tr.effects) if (e.is(setMarks)) return build(tr.state.doc, e.value);
    return tr.docChanged ? build(tr.state.doc, value.marks) : value;
  },
  provide: (f) => [
    EditorView.decorations.from(f, (v) => v.deco),
    gutterLineClass.from(f, (v) => v.gutter),
  ],
});

const theme = EditorView.theme({
  "&": { fontSize: "13px", border: "1px solid #ccc", background: "#fff", height: "100%" },
  ".cm-scroller": { fontFamily: "var(--jp-code-font-family, monospace)", overflow: "auto" },
  ".mt-error-line": { backgroundColor: "#ffd6d6" },
  ".mt-warning-line": { backgroundColor: "#fff4cc" },
  ".mt-step-line": { backgroundColor: "#ffe08a", fontWeight: "bold" },
  ".cm-gutterElement.mt-error-gutter": { backgroundColor: "#d00000", color: "#fff" },
  ".cm-gutterElement.mt-warning-gutter": { backgroundColor: "#e0b000", color: "#fff" },
});

function render({ model, el }) {
  let fromModel = false;   // the echo guard: a change made from Python is not sent back
  let timer = null;
  const send = (view) => {
    timer = null;
    const text = view.state.doc.toString();
    if (text !== model.get("text")) {
      model.set("text", text);
      model.save_changes();
    }
  };
  const view = new EditorView({
    parent: el,
    state: EditorState.create({
      doc: model.get("text"),
      extensions: [
        lineNumbers(), history(), drawSelection(), highlightActiveLine(),
        keymap.of([...defaultKeymap, ...historyKeymap]),
        marksField, theme,
        EditorView.updateListener.of((u) => {
          if (!u.docChanged || fromModel) return;
          if (timer !== null) clearTimeout(timer);
          timer = setTimeout(() => send(u.view), model.get("debounce_ms"));
        }),
      ],
    }),
  });
  el.classList.add("mt-editor");
  el.style.height = model.get("height");
  // keys typed in the editor stay in it (not notebook shortcuts)
  el.addEventListener("keydown", (e) => e.stopPropagation());

  const onText = () => {
    const text = model.get("text");
    if (text === view.state.doc.toString()) return;
    if (timer !== null) { clearTimeout(timer); timer = null; }
    fromModel = true;
    try {
      view.dispatch({ changes: { from: 0, to: view.state.doc.length, insert: text } });
    } finally {
      fromModel = false;
    }
  };
  const onMarks = () => {
    view.dispatch({ effects: setMarks.of({
      error: model.get("error_line") || 0,
      warnings: model.get("warning_lines") || [],
      step: model.get("step_line") || 0,
    }) });
  };
  const onHeight = () => { el.style.height = model.get("height"); };
  model.on("change:text", onText);
  model.on("change:error_line", onMarks);
  model.on("change:warning_lines", onMarks);
  model.on("change:step_line", onMarks);
  model.on("change:height", onHeight);
  onMarks();
  return () => {
    if (timer !== null) clearTimeout(timer);
    model.off("change:text", onText);
    model.off("change:error_line", onMarks);
    model.off("change:warning_lines", onMarks);
    model.off("change:step_line", onMarks);
    model.off("change:height", onHeight);
    view.destroy();
  };
}

export default { render };
