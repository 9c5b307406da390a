within ExporterTests;
package Interfaces "Partial blocks"
end Interfaces;
